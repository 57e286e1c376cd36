// `sortie test SCENARIO...`: mission unit tests (docs/scenarios.md). Every scenario of every file
// runs on the interpreter and, when the mission is compiled in, on its Boost.MSM machine (with
// `--engine msm`, a machine compiled on demand for any mission, app/trials/msm_on_demand.h); every
// expectation prints PASS or FAIL, a failure shows the trace around it, diverging engines are a
// failure, and the last line is `N passed, N failed`. `--format junit` writes one JUnit document
// on stdout instead (the summary line then goes to stderr). Exit 0 all passed, 1 any failed, 2
// usage or bad input: an unreadable or malformed scenario file, a scenario naming what the
// mission lacks, a mission that does not check, a bad `--set`, or `--engine msm` for a mission
// whose machine cannot be compiled (no compiler, a failed compile).
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "app/behaviours/robot_vocabulary.h"
#include "app/cli/command_options.h"
#include "app/trials/engine_registry.h"
#include "dsl/diagnostics.h"
#include "dsl/scenario.h"
#include "dsl/text_trace_sink.h"

namespace sortie::app {

namespace po = boost::program_options;

namespace {

// The runs of one scenario file on one engine, kept for the JUnit document.
struct FileRuns {
  std::unique_ptr<dsl::ScenarioFile> file;
  std::vector<dsl::ScenarioRun> runs;
  std::string engine;
};

std::string ScenarioLabel(const dsl::Scenario& scenario) {
  return scenario.name.empty() ? std::string() : " scenario '" + scenario.name + "'";
}

}  // namespace

int TestCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()(
      "engine", po::value<std::string>()->default_value("both"),
      "interp, msm, or both; msm compiles the mission's machine on demand when it "
      "is not compiled in (docs/engine.md), both runs msm only where it is")(
      "format", po::value<std::string>()->default_value("text"),
      "text (one line per expectation) or junit (a JUnit XML document on stdout)")(
      "scenario", po::value<std::vector<std::string>>(), "scenario files");
  AddSetOption(options);
  po::positional_options_description positional;
  positional.add("scenario", -1);
  const auto parsed =
      ParseCommandOptions(context, "test", "SCENARIO... [OPTIONS]", options, positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) {
    context.out << "\nScenario format: docs/scenarios.md.\n";
    return kExitOk;
  }
  if (parsed->values.count("scenario") == 0) {
    context.err << "sortie test: missing SCENARIO file\n";
    return kExitUsage;
  }
  const std::string engine_choice = parsed->values["engine"].as<std::string>();
  if (engine_choice != "both" && !ParseEngineKind(engine_choice)) {
    context.err << "sortie test: unknown engine '" << engine_choice
                << "' (expected interp, msm or both)\n";
    return kExitUsage;
  }
  const std::string format = parsed->values["format"].as<std::string>();
  if (format != "text" && format != "junit") {
    context.err << "sortie test: --format must be text or junit, not '" << format << "'\n";
    return kExitUsage;
  }
  const bool junit = format == "junit";
  // With --format junit the human report is not printed; its summary goes to stderr.
  std::ostringstream discard;
  std::ostream& out = junit ? static_cast<std::ostream&>(discard) : context.out;
  const dsl::CheckOptions check_options = CheckOptionsFromSet(parsed->values);
  int passed = 0, failed = 0;
  bool input_error = false;
  std::vector<FileRuns> reports;
  for (const std::string& path : parsed->values["scenario"].as<std::vector<std::string>>()) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      context.err << "sortie test: cannot read " << path << "\n";
      input_error = true;
      continue;
    }
    std::stringstream text;
    text << in.rdbuf();
    std::string error;
    auto file = dsl::ParseScenarioFile(text.str(), path, &error);
    if (!file) {
      context.err << error << "\n";
      input_error = true;
      continue;
    }
    const std::string mission =
        (std::filesystem::path(path).parent_path() / file->mission).lexically_normal().string();
    const auto check = CheckMissionForRobot(mission, "", check_options);
    if (!check.result.model) {
      for (const auto& d : check.result.diagnostics) {
        context.err << dsl::FormatDiagnostic(d) << "\n";
      }
      context.err << "sortie test: " << path << ": mission " << mission << " does not check\n";
      input_error = true;
      continue;
    }
    const dsl::MissionModel& model = *check.result.model;
    out << path << " (mission " << model.name << ", " << file->scenarios.size() << " scenario"
        << (file->scenarios.size() == 1 ? "" : "s") << ")\n";
    std::vector<EngineKind> engines;
    if (engine_choice != "msm") engines.push_back(EngineKind::kInterpreter);
    if (engine_choice != "interp") {
      std::string why;
      if (FindCompiledMachine(model, &why) != nullptr ||
          (engine_choice == "msm" && PrepareMsmMachine(model, &context.err, &why) != nullptr)) {
        engines.push_back(EngineKind::kMsm);
      } else if (engine_choice == "msm") {
        // No compiler, or a failed compile: a usage error, not a FAIL.
        context.err << "sortie test: " << path << ": --engine msm: " << why << "\n";
        input_error = true;
        continue;
      } else {
        out << "  (msm skipped: " << why << ")\n";
      }
    }
    auto shared_file = std::make_shared<dsl::ScenarioFile>(std::move(*file));
    std::vector<std::vector<dsl::ScenarioRun>> per_engine;
    for (EngineKind kind : engines) {
      std::vector<dsl::ScenarioRun> runs = dsl::RunScenarioFile(
          *shared_file, model,
          [kind](const dsl::MissionModel& m, dsl::BehaviourHost& host, dsl::MissionClock& clock) {
            std::string unused;
            return MakeEngine(kind, m, host, clock, &unused);
          });
      for (std::size_t s = 0; s < runs.size(); ++s) {
        const dsl::Scenario& scenario = shared_file->scenarios[s];
        const dsl::ScenarioRun& run = runs[s];
        if (!scenario.name.empty()) {
          out << "  scenario '" << scenario.name << "' [" << EngineKindName(kind) << "]\n";
        }
        for (const std::string& scenario_error : run.errors) {
          context.err << "sortie test: " << scenario_error << "\n";
          input_error = true;
        }
        if (!run.errors.empty()) continue;
        for (const auto& result : run.results) {
          out << "  " << (result.passed ? "PASS" : "FAIL") << " [" << EngineKindName(kind) << "] "
              << path << ":" << result.line << "  " << result.text;
          if (!result.passed) out << "  -- " << result.failure;
          out << "\n";
        }
        passed += run.passed();
        failed += run.failed();
        if (run.first_failure_record >= 0) {
          out << "  trace around the first failure [" << EngineKindName(kind) << "]"
              << ScenarioLabel(scenario) << ":\n"
              << dsl::TraceAround(run.trace, run.first_failure_record);
        }
      }
      per_engine.push_back(runs);
      reports.push_back({std::make_unique<dsl::ScenarioFile>(*shared_file), std::move(runs),
                         EngineKindName(kind)});
    }
    if (per_engine.size() == 2) {
      for (std::size_t s = 0; s < per_engine[0].size() && s < per_engine[1].size(); ++s) {
        const auto& a = per_engine[0][s].trace;
        const auto& b = per_engine[1][s].trace;
        if (a == b) continue;
        std::size_t at = 0;
        while (at < a.size() && at < b.size() && a[at] == b[at]) ++at;
        out << "  FAIL engines diverge" << ScenarioLabel(shared_file->scenarios[s])
            << " at record #" << at << "\n  interp:\n"
            << dsl::TraceAround(a, static_cast<int>(at)) << "  msm:\n"
            << dsl::TraceAround(b, static_cast<int>(at));
        ++failed;
      }
    }
  }
  if (junit) {
    std::vector<dsl::JunitSuite> suites;
    for (const FileRuns& report : reports) {
      suites.push_back({report.file.get(), &report.runs, report.engine});
    }
    context.out << dsl::FormatJunit(suites);
    context.err << passed << " passed, " << failed << " failed\n";
  } else {
    context.out << passed << " passed, " << failed << " failed\n";
  }
  if (input_error) return kExitUsage;
  return failed > 0 ? kExitFailure : kExitOk;
}

}  // namespace sortie::app
