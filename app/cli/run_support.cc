#include "app/cli/run_support.h"
#include "app/cli/commands.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include "dsl/diagnostics.h"
#include "dsl/text_trace_sink.h"
#include "hw/sim/sim_hardware.h"

namespace sortie::app {

namespace fs = std::filesystem;

std::optional<std::string> ReadWholeFile(const std::string& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return std::move(text).str();
}

TrialSetup TrialSetupOf(const LoadedRun& loaded) {
  TrialSetup setup;
  setup.model = &*loaded.check.result.model;
  setup.vocabulary = &*loaded.check.vocabulary;
  setup.world = loaded.world;
  setup.octree = loaded.octree;
  setup.faults = loaded.faults;
  return setup;
}

namespace {

fs::path ExecutableFolder() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  return error ? fs::path() : self.parent_path();
}

}  // namespace

std::string ShippedPath(const std::string& relative) {
  std::vector<fs::path> roots;
  if (const char* home = std::getenv("SORTIE_HOME")) roots.emplace_back(home);
  const fs::path exe = ExecutableFolder();
  if (!exe.empty()) {
    roots.push_back(exe.parent_path());
    roots.push_back(exe);
    roots.push_back(exe.parent_path() / "share" / "sortie");  // installed: PREFIX/bin/sortie
  }
  roots.emplace_back(".");
  for (const fs::path& root : roots) {
    std::error_code error;
    const fs::path candidate = root / relative;
    if (fs::exists(candidate, error)) return candidate.lexically_normal().string();
  }
  return relative;
}

bool LoadRun(const std::string& mission_path, const std::string& world_override,
             const std::string& faults_path, std::ostream& err, LoadedRun* loaded,
             const dsl::CheckOptions& check_options) {
  const auto text = ReadWholeFile(mission_path);
  if (!text) {
    err << "sortie run: " << mission_path << ": cannot read the mission file\n";
    loaded->exit_code = kExitUsage;
    return false;
  }
  loaded->mission_text = *text;
  loaded->check = CheckMissionForRobot(mission_path, "", check_options);
  const dsl::CheckResult& result = loaded->check.result;
  for (const dsl::Diagnostic& diagnostic : result.diagnostics) {
    if (diagnostic.severity == dsl::Severity::kError) err << dsl::FormatDiagnostic(diagnostic);
  }
  if (!result.ok()) {
    err << "sortie run: " << mission_path << " has " << result.ErrorCount()
        << " error(s); see `sortie check " << mission_path << "`\n";
    loaded->exit_code = kExitUsage;  // a mission that does not check is bad input, as any other
    return false;
  }

  std::string world = world_override;
  if (world.empty()) {
    if (result.model->world.empty()) {
      err << "sortie run: " << mission_path << " names no `world`; give one with --world\n";
      loaded->exit_code = kExitUsage;
      return false;
    }
    world = (fs::path(mission_path).parent_path() / result.model->world).string();
  }
  loaded->world_path = world;
  try {
    loaded->world = world::LoadWorldFile(world);
    loaded->octree = world::LoadOctomap(loaded->world);
  } catch (const std::exception& error) {
    err << "sortie run: " << error.what() << "\n";
    loaded->exit_code = kExitUsage;
    return false;
  }

  if (!faults_path.empty()) {
    const auto faults_text = ReadWholeFile(faults_path);
    if (!faults_text) {
      err << "sortie run: " << faults_path << ": cannot read the fault scenario\n";
      loaded->exit_code = kExitUsage;
      return false;
    }
    loaded->faults_text = *faults_text;
    try {
      loaded->faults = hw::sim::ParseFaultScenario(*faults_text, faults_path);
      hw::sim::CheckFaultsProducible(loaded->faults, loaded->world);
    } catch (const std::exception& error) {
      err << "sortie run: " << error.what() << "\n";
      loaded->exit_code = kExitUsage;
      return false;
    }
  }
  return true;
}

std::optional<dsl::EventScript> LoadEventScript(const dsl::MissionModel& model,
                                                const std::string& path, std::string* error) {
  const auto text = ReadWholeFile(path);
  if (!text) {
    *error = path + ": cannot read the event script";
    return std::nullopt;
  }
  std::optional<dsl::EventScript> script = dsl::ParseEventScript(*text, path, error);
  if (!script) return std::nullopt;
  // The checker's own check of an `operator` section: a state or event the mission does not
  // have, or arguments that do not match, is refused now, not silently never (or only at run
  // time) played.
  const std::vector<dsl::ScriptProblem> problems = dsl::CheckEventScript(model, *script);
  if (problems.empty()) return script;
  error->clear();
  for (const dsl::ScriptProblem& problem : problems) {
    *error += (error->empty() ? "" : "\n") + path + ":" + std::to_string(problem.line) + ": " +
              problem.code + " " + problem.message + " (" + problem.hint + ")";
  }
  return std::nullopt;
}

std::optional<dsl::EventScript> UnattendedOperatorScript(const dsl::MissionModel& model,
                                                         const std::string& events_path,
                                                         std::string* error) {
  if (!events_path.empty()) return LoadEventScript(model, events_path, error);
  if (model.operator_declared) {
    const std::string where =
        model.operator_location.file.empty() ? "<operator section>" : model.operator_location.file;
    return dsl::ParseEventScript(model.operator_script, where, error);
  }
  return dsl::EventScript{};  // no operator: nothing is sent, no event name is guessed
}

std::vector<CampaignParameter> CampaignParametersOf(const dsl::MissionModel& model) {
  std::vector<CampaignParameter> parameters;
  for (const dsl::MissionParameter& parameter : model.parameters) {
    parameters.push_back({parameter.name, parameter.text, parameter.overridden});
  }
  return parameters;
}

bool ResumedOverrides(const std::vector<CampaignParameter>& recorded, std::int64_t campaign_id,
                      std::ostream& err, dsl::CheckOptions* options) {
  std::vector<std::string> overrides;
  std::string recorded_text;
  for (const CampaignParameter& parameter : recorded) {
    if (!parameter.overridden) continue;
    overrides.push_back(parameter.name + "=" + parameter.value);
    recorded_text += (recorded_text.empty() ? "" : " ") + overrides.back();
  }
  if (!options->overrides.empty() && options->overrides != overrides) {
    std::string given;
    for (const std::string& text : options->overrides) given += (given.empty() ? "" : " ") + text;
    err << "sortie run: campaign " << campaign_id << " was run with --set '"
        << (recorded_text.empty() ? "(none)" : recorded_text) << "', not '" << given
        << "'; refusing to mix results\n";
    return false;
  }
  options->overrides = std::move(overrides);
  return true;
}

std::string DatabaseErrorText(const std::string& db_path, const std::exception& error) {
  const std::string message = error.what();
  const auto starts_with = [&message](const std::string& prefix) {
    return message.compare(0, prefix.size(), prefix) == 0;
  };
  if (starts_with(db_path + ":") || starts_with("'" + db_path + "'")) return message;
  return db_path + ": " + message;
}

void PrintTrace(std::ostream& out, const std::vector<dsl::TraceRecord>& trace) {
  for (const dsl::TraceRecord& record : trace) out << dsl::FormatTraceRecord(record) << "\n";
}

ScopedStopSignals::ScopedStopSignals(void (*handler)(int)) {
  struct sigaction action {};
  action.sa_handler = handler;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous_int_);
  sigaction(SIGTERM, &action, &previous_term_);
}

ScopedStopSignals::~ScopedStopSignals() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

}  // namespace sortie::app
