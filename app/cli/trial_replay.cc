#include "app/cli/trial_replay.h"

#include <nlohmann/json.hpp>

#include <array>
#include <charconv>
#include <sstream>

#include "app/cli/campaign_content.h"
#include "app/cli/run_support.h"
#include "app/trials/engine_registry.h"
#include "app/trials/source_hash.h"
#include "app/trials/trial_runner.h"

#ifndef SORTIE_VERSION
#error "SORTIE_VERSION is set by app/CMakeLists.txt"
#endif

namespace sortie::app {

namespace {

std::string Number(double value) {
  std::array<char, 32> buffer;
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return error == std::errc() ? std::string(buffer.data(), end) : std::string("?");
}

std::string Quoted(const std::string& text) { return text.empty() ? "(none)" : "'" + text + "'"; }

// The first field in which two trace records differ, as "field: stored X, replayed Y".
std::string RecordDifference(const dsl::TraceRecord& a, const dsl::TraceRecord& b) {
  const auto text = [](const std::string& field, const std::string& x, const std::string& y) {
    return field + ": stored " + x + ", replayed " + y;
  };
  if (a.time != b.time) return text("time", Number(a.time), Number(b.time));
  if (a.kind != b.kind) {
    return text("kind", std::string(TraceKindName(a.kind)), std::string(TraceKindName(b.kind)));
  }
  if (a.from != b.from) return text("from_state", Quoted(a.from), Quoted(b.from));
  if (a.event != b.event) return text("event", Quoted(a.event), Quoted(b.event));
  if (a.to != b.to) return text("to_state", Quoted(a.to), Quoted(b.to));
  if (a.transition != b.transition) {
    return text("row_index", std::to_string(a.transition), std::to_string(b.transition));
  }
  if (a.reason != b.reason) return text("reason", Quoted(a.reason), Quoted(b.reason));
  if (GuardsToJson(a.guards) != GuardsToJson(b.guards)) {
    return text("guards", GuardsToJson(a.guards), GuardsToJson(b.guards));
  }
  if (ArgumentsToJson(a.event_arguments) != ArgumentsToJson(b.event_arguments)) {
    return text("arguments", ArgumentsToJson(a.event_arguments),
                ArgumentsToJson(b.event_arguments));
  }
  if (a.detail != b.detail) return text("detail", Quoted(a.detail), Quoted(b.detail));
  return "";
}

std::string FormatRecord(const dsl::TraceRecord& r) {
  return std::string(TraceKindName(r.kind)) + " " + r.from + " --" + r.event + "--> " + r.to;
}

std::string SummaryDifference(const TrialResult& a, const TrialResult& b) {
  std::ostringstream out;
  const auto field = [&out](const char* name, const std::string& x, const std::string& y) {
    if (x != y && out.tellp() == 0) out << name << ": stored " << x << ", replayed " << y;
  };
  field("outcome", a.outcome == TrialOutcome::kSuccess ? "success" : "failure",
        b.outcome == TrialOutcome::kSuccess ? "success" : "failure");
  field("failure_mode", Quoted(a.failure_mode), Quoted(b.failure_mode));
  field("failure_detail", Quoted(a.failure_detail), Quoted(b.failure_detail));
  field("packages_placed", std::to_string(a.packages_placed), std::to_string(b.packages_placed));
  field("packages_total", std::to_string(a.packages_total), std::to_string(b.packages_total));
  field("sim_time", Number(a.sim_time), Number(b.sim_time));
  field("picks", std::to_string(a.picks.size()) + " rows",
        std::to_string(b.picks.size()) + " rows");
  if (out.tellp() == 0 && a.picks != b.picks) out << "picks: the rows differ";
  if (out.tellp() == 0 && a.tracking != b.tracking) out << "tracking: the metrics differ";
  if (out.tellp() == 0 && a.picking_tracking != b.picking_tracking) {
    out << "tracking while picking: the metrics differ";
  }
  if (out.tellp() == 0 && a.faults_injected != b.faults_injected) {
    out << "injected faults: the rows differ (which took effect, when, and what they did)";
  }
  return out.str();
}

}  // namespace

ReplayReport ReplayStoredTrial(const TrialDatabase& database, std::int64_t campaign_id,
                               int trial_index, const ReplayOptions& options) {
  ReplayReport report;
  const CampaignRecord campaign = database.ReadCampaign(campaign_id);
  const std::optional<StoredTrial> stored = database.ReadTrial(campaign_id, trial_index);
  if (!stored) {
    report.problem = "campaign " + std::to_string(campaign_id) + " has no trial " +
                     std::to_string(trial_index) + " (yet)";
    return report;
  }
  if (const auto hardware = database.ReadHardwareTrial(campaign_id, trial_index)) {
    report.problem = "the trial was flown on hardware (" + hardware->hardware_path +
                     "): a real vehicle's flight cannot be replayed in simulation";
    return report;
  }
  if (!campaign.content_recorded) {
    report.problem = "campaign " + std::to_string(campaign_id) +
                     " did not record its inputs by content (created by sortie " +
                     campaign.sortie_version + " with database schema " +
                     std::to_string(database.schema_version() < 2 ? 1 : 2) +
                     " or without them): nothing to replay it from";
    return report;
  }
  if (campaign.sortie_version != SORTIE_VERSION) {
    report.mismatches.push_back("recorded by sortie " + campaign.sortie_version +
                                ", replayed by sortie " + SORTIE_VERSION);
  }
  if (campaign.sortie_source != SortieSourceHash()) {
    report.mismatches.push_back("recorded by a build of source " + campaign.sortie_source +
                                ", replayed by source " + std::string(SortieSourceHash()) +
                                ": a divergence may come from the code, not the inputs");
  }
  const std::vector<CampaignFile> files = database.CampaignFiles(campaign_id);
  for (const CampaignFile& file : files) {
    if (Sha256Hex(file.content) != file.sha256) {
      report.mismatches.push_back(file.role + " " + file.path +
                                  ": its content in the database does not match its recorded "
                                  "SHA-256 " +
                                  file.sha256 + " (edited after the campaign ran)");
    }
  }
  {
    // The campaign-level hash over every file, so that an edit of content and sha256 together
    // (or a removed file) is reported too.
    std::string text;
    for (const CampaignFile& file : files) {
      text += file.role + '\0' + file.path + '\0' + file.sha256 + '\n';
    }
    if (Sha256Hex(text) != campaign.inputs_hash) {
      report.mismatches.push_back("the campaign's files do not match its recorded inputs_hash " +
                                  campaign.inputs_hash);
    }
  }
  const nlohmann::json parameters =
      nlohmann::json::parse(campaign.parameters, nullptr, /*allow_exceptions=*/false);
  if (!parameters.is_object()) {
    report.problem = "campaign " + std::to_string(campaign_id) + ": unreadable parameters '" +
                     campaign.parameters + "'";
    return report;
  }
  if (parameters.value("monitor", false)) {
    report.problem =
        "the trial was flown by a person at the live console (--monitor): their "
        "events cannot be replayed";
    return report;
  }

  std::unique_ptr<MaterializedCampaign> inputs;
  try {
    inputs = std::make_unique<MaterializedCampaign>(files);
  } catch (const std::exception& error) {
    report.problem = error.what();
    return report;
  }
  std::ostringstream load_errors;
  LoadedRun loaded;
  // The mission's parameters as the campaign ran them (--set overrides, issue 15).
  dsl::CheckOptions check_options;
  ResumedOverrides(database.CampaignParameters(campaign_id), campaign_id, load_errors,
                   &check_options);
  if (!LoadRun(inputs->PathOf("mission"), inputs->PathOf("world"), inputs->PathOf("faults"),
               load_errors, &loaded, check_options)) {
    report.problem = "the recorded inputs no longer load: " + load_errors.str();
    return report;
  }
  const auto engine = ParseEngineKind(campaign.engine);
  const auto controller = ParseTrackingController(campaign.controller);
  if (!engine || !controller) {
    report.problem = "this sortie has no engine '" + campaign.engine + "' or tracker '" +
                     campaign.controller + "'";
    return report;
  }
  if (*engine == EngineKind::kMsm) {  // a mission not compiled in: compiled on demand
    std::string error;
    if (!PrepareMsmMachine(*loaded.check.result.model, options.progress, &error)) {
      report.problem = "--engine msm: " + error;
      return report;
    }
  }
  TrialSetup setup = TrialSetupOf(loaded);
  setup.engine = *engine;
  setup.max_sim_time = campaign.max_time;
  setup.safe_wait_limit = parameters.value("safe_wait_limit", setup.safe_wait_limit);
  setup.robot.control_rate_hz = parameters.value("control_rate_hz", setup.robot.control_rate_hz);
  setup.robot.tracking_controller = *controller;
  setup.sample_rate_hz = campaign.sample_rate;
  setup.keep_trace = true;
  std::string script_error;
  auto script = UnattendedOperatorScript(*setup.model, inputs->PathOf("events"), &script_error);
  if (!script) {
    report.problem = script_error;
    return report;
  }
  setup.operator_script = std::move(*script);

  setup.realtime_factor = options.realtime_factor;
  std::unique_ptr<TrialWatcher> watcher;
  TrialResult replayed;
  try {
    if (options.make_watcher) watcher = options.make_watcher(*setup.model, *setup.vocabulary);
    setup.watcher = watcher.get();
    replayed = RunTrial(setup, stored->seed);
  } catch (const std::exception& error) {
    report.problem = std::string("the replay failed: ") + error.what();
    return report;
  }
  report.runnable = true;

  // Through the database's own encoding, so that both sides are compared as stored.
  {
    TrialDatabase scratch(inputs->root() / "replay.db");
    CampaignSpec spec;
    spec.trial_count = 1;
    spec.sample_rate = campaign.sample_rate;
    const std::int64_t id = scratch.CreateCampaign(spec);
    scratch.WriteTrial(id, 0, stored->seed, replayed);
    replayed = scratch.ReadTrial(id, 0)->result;
  }
  const TrialResult& original = stored->result;
  report.trace_records = static_cast<std::int64_t>(original.trace.size());
  report.samples = original.samples.count();

  const std::size_t common = std::min(original.trace.size(), replayed.trace.size());
  for (std::size_t i = 0; i < common && report.divergence.empty(); ++i) {
    const std::string difference = RecordDifference(original.trace[i], replayed.trace[i]);
    if (!difference.empty()) {
      report.divergence = "t = " + Number(original.trace[i].time) + " s, transition " +
                          std::to_string(i) + " (" + FormatRecord(original.trace[i]) +
                          "): " + difference;
    }
  }
  if (report.divergence.empty() && original.trace.size() != replayed.trace.size()) {
    const bool stored_longer = original.trace.size() > replayed.trace.size();
    const dsl::TraceRecord& extra = (stored_longer ? original : replayed).trace[common];
    report.divergence = "t = " + Number(extra.time) + " s, transition " + std::to_string(common) +
                        ": stored " + (stored_longer ? FormatRecord(extra) : "(end of trace)") +
                        ", replayed " + (stored_longer ? "(end of trace)" : FormatRecord(extra));
  }
  if (report.divergence.empty()) {
    if (const auto d = FirstSampleDivergence(original.samples, replayed.samples)) {
      report.divergence = "t = " + Number(d->time) + " s, sample " + std::to_string(d->sample) +
                          " of " + d->channel + (d->field.empty() ? "" : "." + d->field) +
                          ": stored " + d->stored + ", replayed " + d->replayed;
    }
  }
  if (report.divergence.empty()) {
    const std::string difference = SummaryDifference(original, replayed);
    if (!difference.empty()) report.divergence = "trial summary: " + difference;
  }
  report.identical = report.divergence.empty();
  return report;
}

}  // namespace sortie::app
