// `sortie run`: one simulated trial of a mission, or a campaign of seeded trials logged to the
// trial database. With no mission, the shipped default campaign: pick_place on the warehouse
// world with the thesis's fault mix (Table 6.4).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "app/behaviours/robot_vocabulary.h"
#include "app/cli/campaign_content.h"
#include "app/cli/command_options.h"
#include "app/cli/console_watcher.h"
#include "app/cli/run_support.h"
#include "app/trials/campaign.h"
#include "app/trials/campaign_merge.h"
#include "app/trials/engine_registry.h"
#include "app/trials/trial_database.h"
#include "app/trials/trial_runner.h"
#include "world/world_file.h"

namespace sortie::app {

namespace po = boost::program_options;

namespace {

constexpr int kDefaultCampaignTrials = 101;  // as the thesis's Table 6.3

// SIGINT / SIGTERM during a campaign: the first asks the campaign to stop (no new trial starts,
// the ones in flight finish and are committed); a second exits at once, with 128 + the signal
// (the trials in flight are then lost; committed ones never are, and --resume reruns the rest).
std::atomic<bool> stop_requested{false};
std::atomic<int> stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free);

extern "C" void OnStopSignal(int signal_number) {
  int expected = 0;
  if (!stop_signal.compare_exchange_strong(expected, signal_number))
    _exit(kExitSignalBase + signal_number);
  stop_requested.store(true);
  static const char kMessage[] =
      "\nsortie run: stopping: no new trials; finishing the ones in flight (signal again to exit "
      "at once)\n";
  [[maybe_unused]] const ssize_t written = write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
}

void PrintSummary(std::ostream& out, const TrialResult& result, std::uint64_t seed,
                  double wall_seconds) {
  out << "trial seed " << seed << ": "
      << (result.outcome == TrialOutcome::kSuccess ? "success" : "failure");
  if (!result.failure_mode.empty()) out << " (" << result.failure_mode << ")";
  out << "\n  packages placed  " << result.packages_placed << "/" << result.packages_total << "\n";
  int attempts = 0;
  for (const PickRecord& pick : result.picks) attempts += pick.attempts;
  out << "  pick attempts    " << attempts << " over " << result.picks.size() << " packages\n";
  out << std::fixed << std::setprecision(2);
  for (const PickRecord& pick : result.picks) {
    out << "    package " << pick.object_marker << " -> " << pick.destination_slot << ": "
        << (pick.success ? "placed" : "not placed") << ", attempts " << pick.attempts;
    if (pick.pick_time) out << ", pick " << *pick.pick_time << " s";
    if (pick.place_time) out << ", place " << *pick.place_time << " s";
    out << "\n";
  }
  if (result.tracking) {
    const TrackingMetrics& t = *result.tracking;
    const TrackerUsage& usage = result.trackers;
    out << "  trackers         ";
    if (usage.acceleration_periods > 0) {
      out << "acceleration " << usage.acceleration_periods << " periods";
      if (usage.mpc_periods > 0) out << ", ";
    }
    if (usage.mpc_periods > 0) {
      out << "mpc " << usage.mpc_periods << " periods, " << usage.mpc_solves << " solves ("
          << usage.mpc_converged_solves << " converged, " << usage.mpc_failed_solves << " failed)";
    }
    out << "\n";
    out << std::setprecision(1) << "  tracking MAE     x " << 100 * t.mae_x << " cm, y "
        << 100 * t.mae_y << " cm, z " << 100 * t.mae_z << " cm, yaw " << std::setprecision(3)
        << t.mae_yaw << " rad\n";
  }
  out << std::setprecision(1) << "  time             " << result.sim_time << " s simulated, "
      << std::setprecision(2) << wall_seconds << " s wall\n";
  if (!result.failure_detail.empty()) out << "  detail           " << result.failure_detail << "\n";
}

double WallSeconds() {
  using Clock = std::chrono::steady_clock;
  static const Clock::time_point start = Clock::now();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

int RunCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("mission", po::value<std::string>(),
                        "mission file (default: the shipped pick_place)")(
      "world", po::value<std::string>(), "world file (default: the mission's `world`)")(
      "faults", po::value<std::string>(),
      "fault scenario file (default: none for one trial; the thesis mix for the default "
      "campaign)")("no-faults", "run the default campaign without fault injection")(
      "seed", po::value<std::string>()->default_value("1"),
      "seed of the first trial (0 to 2^64-1)")("trials", po::value<int>(),
                                               "run a campaign of N seeded trials")(
      "jobs,j", po::value<int>()->default_value(0),
      "worker threads for a campaign (0: one per core); results never depend on it")(
      "db", po::value<std::string>()->default_value("sortie.db"), "trial database file")(
      "resume", po::value<std::int64_t>()->implicit_value(0),
      "complete an interrupted campaign (ID, default: the latest) without repeating trials")(
      "max-time", po::value<double>()->default_value(900.0), "simulated seconds per trial")(
      "controller", po::value<std::string>(),
      "trajectory tracker: acceleration (6.1)-(6.6), mpc (Stagewise Newton, §6.3.2) or "
      "mpc_manipulator (the MPC on the aerial-manipulator model (5.2)-(5.8)), each with integral "
      "action added (not in the thesis: RobotSystemConfig::integral_gain); default acceleration, "
      "or the resumed campaign's")("trace", "print the trial's trace (single trial)")(
      "hardware", po::value<std::string>(),
      "fly one trial on the hardware of this configuration, on the wall clock (docs/hardware.md)")(
      "monitor", po::value<std::string>(),
      "serve the live console on [ADDR:]PORT (loopback unless ADDR is given; single trial; "
      "docs/console.md)")(
      "realtime", po::value<double>()->implicit_value(1.0),
      "pace the simulated trial against the wall clock, FACTOR times real time (default 1); "
      "results are unchanged")(
      "shard", po::value<std::string>(),
      "run only the K-th of N slices of the campaign's trials (K/N, 1 <= K <= N) into its own "
      "database; join the N databases with `sortie merge` (docs/campaigns.md)")(
      "samples", po::value<std::string>()->default_value("50"),
      "record each trial's time series in the database at RATE Hz of simulated time, or `off` "
      "(docs/database.md, trial_samples)");
  AddEngineOptions(options);
  AddSetOption(options);  // issue 15
  po::positional_options_description positional;
  positional.add("mission", 1);
  const auto parsed =
      ParseCommandOptions(context, "run", "[MISSION] [OPTIONS]", options, positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  const po::variables_map& values = parsed->values;

  auto engine = EngineFromOptions(values, context.err, "run");
  if (!engine) return kExitUsage;
  const bool default_campaign = values.count("mission") == 0;
  const bool resume = values.count("resume") > 0;
  std::optional<TrackingController> controller;
  if (values.count("controller")) {
    controller = ParseTrackingController(values["controller"].as<std::string>());
    if (!controller) {
      context.err << "sortie run: --controller must be acceleration, mpc or mpc_manipulator, got '"
                  << values["controller"].as<std::string>() << "'\n";
      return kExitUsage;
    }
  }
  int jobs = values["jobs"].as<int>();
  if (jobs < 0 || jobs > 64) {
    context.err << "sortie run: --jobs must be between 0 (one per core) and 64, got " << jobs
                << "\n";
    return kExitUsage;
  }
  if (jobs == 0) jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int trials = -1;
  if (values.count("trials")) {
    trials = values["trials"].as<int>();
    if (trials < 1) {
      context.err << "sortie run: --trials must be at least 1, got " << trials << "\n";
      return kExitUsage;
    }
  } else if (default_campaign) {
    trials = kDefaultCampaignTrials;
  }
  // Issue 22: --shard K/N, checked before anything runs.
  std::optional<CampaignShard> shard;
  if (values.count("shard")) {
    std::string error;
    shard = ParseCampaignShard(values["shard"].as<std::string>(), &error);
    if (!shard) {
      context.err << "sortie run: " << error << "\n";
      return kExitUsage;
    }
    if (trials < 0 && !resume) {
      context.err << "sortie run: --shard splits a campaign: give --trials N (or --resume)\n";
      return kExitUsage;
    }
  }

  if (values.count("trace") && (trials >= 0 || resume)) {
    // Issue 17: not silently ignored. Trial i of `--seed S` is `--seed S+i` alone.
    context.err << "sortie run: --trace prints the trace of a single trial, not of a campaign; "
                   "trace trial i of a campaign seeded S with `--seed S+i --trace` (without "
                   "--trials), or read its transitions from the database (docs/database.md)\n";
    return kExitUsage;
  }
  // --resume finishes a campaign with what it was created with (issue 17): its mission and every
  // file it read, its engine, tracker, --set overrides, max time and sample rate come from its
  // record, not from this command line's defaults. An option given here that differs from the
  // record, a recorded file whose content changed, or another sortie is refused with exit 2,
  // naming what differs, before anything runs.
  const std::string db_path = values["db"].as<std::string>();
  std::optional<ResumedCampaign> resumed;
  dsl::CheckOptions check_options = CheckOptionsFromSet(values);  // issue 15: `--set NAME=VALUE`
  if (resume) {
    resumed = ReadResumedCampaign(db_path, values["resume"].as<std::int64_t>(), context.err);
    if (!resumed) return kExitUsage;
    const bool options_agree = ResumeOptionsAgree(*resumed, values, context.err);
    if (!ResumedOverrides(resumed->parameters, resumed->record.id, context.err, &check_options) ||
        !options_agree) {
      return kExitUsage;
    }
    engine = ParseEngineKind(resumed->record.engine);
    controller = ParseTrackingController(resumed->record.controller);
    if (!engine || !controller) {
      context.err << "sortie run: campaign " << resumed->record.id << " was run with engine '"
                  << resumed->record.engine << "' and controller '" << resumed->record.controller
                  << "', which this sortie does not have\n";
      return kExitUsage;
    }
    const std::vector<std::string> changed = ChangedCampaignFiles(resumed->files);
    if (!changed.empty()) {
      RefuseResume(*resumed, changed, context.err);
      return kExitUsage;
    }
  }

  // Load everything before anything runs: bad input exits 2 with its location.
  std::string faults_path;
  if (resumed) {
    faults_path = resumed->faults_path;
  } else if (values.count("faults")) {
    faults_path = values["faults"].as<std::string>();
  } else if (default_campaign && values.count("no-faults") == 0) {
    faults_path = ShippedPath("missions/faults/thesis_mix.toml");
  }
  const std::string mission_path = resumed ? resumed->mission_path
                                   : values.count("mission")
                                       ? values["mission"].as<std::string>()
                                       : ShippedPath("missions/pick_place.mission");
  const std::string events_path = resumed                  ? resumed->events_path
                                  : values.count("events") ? values["events"].as<std::string>()
                                                           : "";
  LoadedRun loaded;
  if (!LoadRun(mission_path,
               resumed                 ? resumed->world_path
               : values.count("world") ? values["world"].as<std::string>()
                                       : "",
               faults_path, context.err, &loaded, check_options)) {
    return loaded.exit_code;
  }
  if (resumed) {
    // The files read now against the recorded ones (an import added by an edit, say).
    std::vector<CampaignFile> files;
    std::string content_error;
    if (!CollectCampaignFiles(loaded, mission_path, faults_path, events_path, &files,
                              &content_error)) {
      context.err << "sortie run: " << content_error << "\n";
      return kExitUsage;
    }
    const std::vector<std::string> differences = CampaignFileListDifferences(resumed->files, files);
    if (!differences.empty()) {
      RefuseResume(*resumed, differences, context.err);
      return kExitUsage;
    }
  }
  // The operator's script, checked against the mission (a state or event it does not have, or
  // arguments that do not match, exit 2 with FILE:LINE: CODE) before anything is compiled, flown
  // or run. RunOnHardware reads it again for its own rule (no script unless one is given).
  std::optional<dsl::EventScript> operator_script;
  {
    std::string error;
    operator_script = UnattendedOperatorScript(*loaded.check.result.model, events_path, &error);
    if (!operator_script) {
      context.err << "sortie run: " << error << "\n";
      return kExitUsage;
    }
  }
  // --engine msm for a mission not compiled in: its machine is compiled (or taken from the
  // cache) now, once for every worker, and a failure exits 2 before any trial.
  if (*engine == EngineKind::kMsm) {
    std::string error;
    if (!PrepareMsmMachine(*loaded.check.result.model, &context.err, &error)) {
      context.err << "sortie run: --engine msm: " << error << "\n";
      return kExitUsage;
    }
  }
  if (values.count("hardware")) {
    return RunOnHardware(values["hardware"].as<std::string>(), mission_path, loaded, values,
                         context);
  }

  TrialSetup setup = TrialSetupOf(loaded);
  setup.engine = *engine;
  setup.robot.tracking_controller = controller.value_or(TrackingController::kAcceleration);
  setup.max_sim_time = resumed ? resumed->record.max_time : values["max-time"].as<double>();
  if (!std::isfinite(setup.max_sim_time) || setup.max_sim_time <= 0.0) {
    context.err << "sortie run: --max-time must be a positive number of simulated seconds, got "
                << values["max-time"].as<double>() << "\n";
    return kExitUsage;
  }
  setup.keep_trace = true;
  if (resumed) {
    setup.sample_rate_hz = resumed->record.sample_rate;  // as the campaign's other trials (0: none)
  } else if (const auto rate = ParseSampleRate(values["samples"].as<std::string>())) {
    setup.sample_rate_hz = *rate;
  } else {
    context.err << "sortie run: --samples must be a rate in Hz (at most 1000) or off, got '"
                << values["samples"].as<std::string>() << "'\n";
    return kExitUsage;
  }
  setup.operator_script = std::move(*operator_script);
  std::optional<MonitorAddress> monitor_address;
  if (values.count("monitor")) {
    std::string error;
    monitor_address = ParseMonitorAddress(values["monitor"].as<std::string>(), &error);
    if (!monitor_address) {
      context.err << "sortie run: " << error << "\n";
      return kExitUsage;
    }
    if (trials >= 0 || resume) {
      context.err << "sortie run: --monitor watches a single trial (no --trials or --resume)\n";
      return kExitUsage;
    }
    // The operator at the console drives the mission: no unattended script unless --events.
    if (values.count("events") == 0) setup.operator_script = {};
  }
  if (values.count("realtime")) {
    setup.realtime_factor = values["realtime"].as<double>();
    if (!(setup.realtime_factor > 0.0) || setup.realtime_factor > 1000.0) {
      context.err << "sortie run: --realtime FACTOR must be in (0, 1000], got "
                  << setup.realtime_factor << "\n";
      return kExitUsage;
    }
  }
  std::string engine_error;
  {
    // Refuse an engine that cannot run this mission before any trial starts.
    dsl::ManualClock probe_clock;
    struct NullHost final : dsl::BehaviourHost {
      void RunAction(const dsl::BehaviourCall&, dsl::EventArguments) override {}
      bool EvaluateGuard(const dsl::BehaviourCall&, dsl::EventArguments) override { return false; }
      bool PollInternalAction(const dsl::BehaviourCall&, double,
                              std::vector<dsl::Value>&) override {
        return false;
      }
    } host;
    if (!MakeEngine(*engine, *setup.model, host, probe_clock, &engine_error)) {
      context.err << "sortie run: " << engine_error << "\n";
      return kExitUsage;
    }
  }

  // Read as text: Program_options would take "-1" as 2^64-1.
  const std::string seed_text = values["seed"].as<std::string>();
  std::uint64_t seed = 0;
  const auto [seed_end, seed_status] =
      std::from_chars(seed_text.data(), seed_text.data() + seed_text.size(), seed);
  if (seed_status != std::errc() || seed_end != seed_text.data() + seed_text.size() ||
      seed_text.empty()) {
    context.err << "sortie run: --seed must be an integer from 0 to 18446744073709551615, got '"
                << seed_text << "'\n";
    return kExitUsage;
  }
  if (resumed && !ResumedSettingsAgree(*resumed, setup, context.err)) return kExitUsage;
  std::optional<TrialDatabase> database;
  try {
    database.emplace(db_path);
  } catch (const TrialDatabaseError& error) {
    context.err << "sortie run: " << DatabaseErrorText(db_path, error) << "\n";
    return kExitUsage;
  }

  std::optional<CampaignClaim> claim;  // issue 17: one process runs a campaign at a time
  std::int64_t campaign_id = 0;
  try {
    if (resumed) {
      campaign_id = resumed->record.id;
      shard = resumed->shard;
    } else {
      if (shard && database->LatestCampaign()) {
        context.err << "sortie run: " << db_path << " already holds a campaign; a shard goes into "
                    << "a database of its own (sortie merge takes one campaign per file)\n";
        return kExitUsage;
      }
      CampaignSpec spec;
      spec.mission_name = setup.model->name;
      spec.mission_path = mission_path;
      spec.mission_text = loaded.mission_text;
      spec.world = loaded.world_path;
      spec.fault_scenario_path = faults_path;
      spec.fault_scenario_text = loaded.faults_text;
      spec.seed = seed;
      spec.trial_count = trials > 0 ? trials : 1;
      spec.engine = EngineKindName(*engine);
      spec.controller = TrackingControllerName(setup.robot.tracking_controller);
      spec.controller_config = ControllerConfigJson(setup.robot);
      // Everything else that decides the results, by content (replay needs nothing else).
      std::string content_error;
      if (!CollectCampaignFiles(loaded, mission_path, faults_path, events_path, &spec.files,
                                &content_error)) {
        context.err << "sortie run: " << content_error << "\n";
        return kExitUsage;
      }
      spec.max_time = setup.max_sim_time;
      spec.sample_rate = setup.sample_rate_hz;
      spec.parameters = RunParametersJson(setup, monitor_address.has_value());
      spec.mission_parameters = CampaignParametersOf(*setup.model);  // issue 15
      campaign_id = database->CreateCampaign(spec);
      if (shard) RecordCampaignShard(db_path, campaign_id, *shard);
    }
    claim.emplace(*database, campaign_id);
  } catch (const TrialDatabaseError& error) {
    context.err << "sortie run: " << DatabaseErrorText(db_path, error) << "\n";
    return kExitUsage;
  } catch (const CampaignMergeError& error) {
    context.err << "sortie run: " << error.what() << "\n";
    return kExitUsage;
  }

  const TrialFunction trial = [&setup](int, std::uint64_t trial_seed) {
    return RunTrial(setup, trial_seed);
  };

  std::unique_ptr<ConsoleWatcher> watcher;
  if (monitor_address) {
    watcher = std::make_unique<ConsoleWatcher>(*monitor_address, *setup.model, *setup.vocabulary,
                                               context.out, context.err);
    setup.watcher = watcher.get();
  }
  if (trials < 0 && !resume) {
    // One trial: fly it, print its summary, log it as a campaign of one.
    const double started = WallSeconds();
    TrialResult result;
    try {
      result = trial(0, TrialSeed(seed, 0));
    } catch (const std::exception& error) {
      context.err << "sortie run: " << error.what() << "\n";
      return kExitUsage;
    }
    result.wall_time = WallSeconds() - started;
    if (values.count("trace")) PrintTrace(context.out, result.trace);
    PrintSummary(context.out, result, TrialSeed(seed, 0), result.wall_time);
    try {
      database->WriteTrial(campaign_id, 0, TrialSeed(seed, 0), result);
    } catch (const TrialDatabaseError& error) {
      context.err << "sortie run: " << DatabaseErrorText(db_path, error) << "\n";
      return kExitUsage;
    }
    context.out << "  logged           campaign " << campaign_id << " in " << db_path << "\n";
    return result.outcome == TrialOutcome::kSuccess ? kExitOk : kExitFailure;
  }

  CampaignOptions campaign_options;
  campaign_options.jobs = jobs;
  campaign_options.wall_clock = WallSeconds;
  // Progress and failures as they happen go to stderr, never into the results (issue 17).
  campaign_options.progress = &context.err;
  campaign_options.progress_is_terminal = isatty(STDERR_FILENO) == 1;
  campaign_options.stop_requested = &stop_requested;
  campaign_options.shard = shard;
  CampaignReport report;
  {
    stop_requested.store(false);
    stop_signal.store(0);
    const ScopedStopSignals signals(OnStopSignal);
    report = RunCampaign(*database, campaign_id, trial, campaign_options);
  }
  if (report.status == CampaignReport::Status::kStopped && stop_signal.load() != 0) {
    context.err << "sortie run: stopped by signal " << stop_signal.load() << ": "
                << report.trials_before + report.trials_run << " of " << report.trials_total
                << " trials committed; finish with `sortie run --resume " << campaign_id << " --db "
                << db_path << "`\n";
    return kExitSignalBase + stop_signal.load();
  }
  if (report.status == CampaignReport::Status::kDatabaseError ||
      report.status == CampaignReport::Status::kTrialError) {
    context.err << "sortie run: " << report.error << "\n";
    return kExitUsage;
  }
  context.out << "campaign " << campaign_id << " (" << db_path << "): ";
  if (shard) context.out << "shard " << shard->index << "/" << shard->count << ", ";
  context.out << report.trials_total << " trials, " << report.trials_run << " run now, "
              << report.successes << " successful; " << std::fixed << std::setprecision(1)
              << report.wall_seconds << " s wall\n"
              << "statistics: sortie stats " << db_path << " --campaign " << campaign_id << "\n";
  return report.successes == report.trials_total ? kExitOk : kExitFailure;
}

}  // namespace sortie::app
