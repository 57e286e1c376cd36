// `sortie run MISSION --hardware robot.toml` (issues 18, 19): the mission flown on the drivers of
// a hardware configuration, on the wall clock, logged to the trial database as a hardware trial.
//
// Before anything arms, in order, each exit 2 with its reason: the operator script checked against
// the mission (by `sortie run`, before it calls RunOnHardware), the configuration
// (file:line:col), options that make no sense on hardware, the mission's W005 lint as an error
// (an airborne state with no path to a safe state under abort), the override event against the
// mission, the database, the autopilot's endpoint and heartbeat within connect_timeout_s, the
// arming checks, and the arm and gripper on their servo bus.
//
// Then the trial (app/hardware/hardware_trial.h), its trace printed as it happens (so --trace
// changes nothing on hardware). Ctrl-C (SIGINT) or SIGTERM: the mission's abort
// event, then landing and disarming, the trial recorded, exit 128 + signal.
#include <atomic>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/cli/command_options.h"
#include "app/cli/hardware_console.h"
#include "app/cli/run_support.h"
#include "app/hardware/hardware_config.h"
#include "app/hardware/hardware_rig.h"
#include "app/hardware/hardware_session.h"
#include "app/hardware/hardware_trial.h"
#include "app/trials/trial_database.h"

namespace sortie::app {

namespace {

std::atomic<bool> g_hardware_stop{false};
std::atomic<int> g_hardware_signal{0};
extern "C" void OnHardwareStop(int signal) {
  g_hardware_signal.store(signal);
  g_hardware_stop.store(true);
}

// The trace as it happens, for whoever watches the flight (and tests that wait for a state).
class LiveTracePrinter final : public dsl::TraceSink {
 public:
  explicit LiveTracePrinter(std::ostream& out) : out_(out) {}
  void Record(const dsl::TraceRecord& record) override {
    dsl::TraceRecord numbered = record;
    numbered.sequence = count_++;
    PrintTrace(out_, {numbered});
    out_ << std::flush;
  }

 private:
  std::ostream& out_;
  std::uint64_t count_ = 0;
};

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

int RunOnHardware(const std::string& hardware_path, const std::string& mission_path,
                  const LoadedRun& loaded, const boost::program_options::variables_map& values,
                  const CommandContext& context) {
  HardwareConfig config;
  try {
    config = LoadHardwareConfig(hardware_path);
  } catch (const HardwareConfigError& error) {
    context.err << "sortie run: " << error.what() << "\n";
    return kExitUsage;
  }
  for (const char* option : {"trials", "resume", "faults", "realtime", "jobs"}) {
    if (values.count(option) == 0 || values[option].defaulted()) continue;
    context.err << "sortie run: --" << option << " does not apply to --hardware (one trial on the "
                << "wall clock; faults come from the vehicle, e.g. `sortie vehicle --faults`)\n";
    return kExitUsage;
  }
  int refusals = 0;
  for (const dsl::Diagnostic& diagnostic : loaded.check.result.diagnostics) {
    if (diagnostic.code != "W005") continue;
    context.err << diagnostic.location.file << ":" << diagnostic.location.line << ":"
                << diagnostic.location.column
                << ": error: W005 is an error on hardware: " << diagnostic.message << "\n";
    ++refusals;
  }
  if (refusals > 0) {
    context.err << "sortie run: refusing to fly on hardware: " << refusals
                << " airborne state(s) without a path to a safe state under abort\n";
    return kExitUsage;
  }
  const dsl::MissionModel& model = *loaded.check.result.model;

  HardwareTrialSetup setup;
  setup.model = &model;
  setup.vocabulary = &*loaded.check.vocabulary;
  setup.world = loaded.world;
  setup.octree = loaded.octree;
  if (!config.override_event.empty()) {
    setup.override_event = model.FindEvent(config.override_event);
    if (setup.override_event < 0) {
      context.err << "sortie run: " << hardware_path << ": autopilot.override_event: mission "
                  << model.name << " declares no event '" << config.override_event << "'\n";
      return kExitUsage;
    }
  }
  auto engine = EngineFromOptions(values, context.err, "run");
  if (!engine) return kExitUsage;
  setup.engine = *engine;
  setup.max_time = values["max-time"].as<double>();
  if (!std::isfinite(setup.max_time) || setup.max_time <= 0.0) {
    context.err << "sortie run: --max-time must be a positive number of seconds\n";
    return kExitUsage;
  }
  if (values.count("controller")) {
    const auto controller = ParseTrackingController(values["controller"].as<std::string>());
    if (!controller) {
      context.err << "sortie run: --controller must be acceleration, mpc or mpc_manipulator\n";
      return kExitUsage;
    }
    setup.robot.tracking_controller = *controller;
  }
  // The operator: --events, else the mission's `operator` section, else none (the console, or
  // nobody). Never the legacy guessed script: nothing takes off on hardware unless asked.
  if (values.count("events") > 0 || model.operator_declared) {
    std::string error;
    auto script = UnattendedOperatorScript(
        model, values.count("events") ? values["events"].as<std::string>() : "", &error);
    if (!script) {
      context.err << "sortie run: " << error << "\n";
      return kExitUsage;
    }
    setup.operator_script = std::move(*script);
  }

  std::unique_ptr<HardwareConsoleWatcher> console;
  if (values.count("monitor")) {
    std::string error;
    const auto address = ParseMonitorAddress(values["monitor"].as<std::string>(), &error);
    if (!address) {
      context.err << "sortie run: " << error << "\n";
      return kExitUsage;
    }
    console = std::make_unique<HardwareConsoleWatcher>(*address, model, *setup.vocabulary,
                                                       setup.world, context.out, context.err);
    setup.watcher = console.get();
  }

  // The database before the vehicle: a path that cannot be written must not cost a flight.
  const std::string db_path = values["db"].as<std::string>();
  std::optional<TrialDatabase> database;
  try {
    database.emplace(db_path);
  } catch (const TrialDatabaseError& error) {
    context.err << "sortie run: " << DatabaseErrorText(db_path, error) << "\n";
    return kExitUsage;
  }

  const hw::mavlink::SteadyClock clock;
  ConnectResult connected = ConnectAutopilot(config, clock);
  if (!connected.autopilot) {
    context.err << "sortie run: " << connected.error << "\n";
    return kExitUsage;
  }
  const auto failures = ArmingCheckFailures(config, *connected.autopilot);
  for (const std::string& failure : failures) {
    context.err << "sortie run: arming check failed: " << failure << "\n";
  }
  if (!failures.empty()) return kExitUsage;
  {
    const auto& autopilot = *connected.autopilot;
    context.out << "sortie run: pre-flight checks passed: vehicle system "
                << int{autopilot.vehicle_system_id()} << " ("
                << hw::mavlink::ToString(config.autopilot.dialect) << "), mode "
                << hw::mavlink::ToString(autopilot.vehicle_mode()) << ", battery "
                << autopilot.battery().remaining_percent << " %\n";
  }
  HardwareRig rig(config, std::move(connected.autopilot), clock);
  if (!rig.ok()) {
    context.err << "sortie run: " << rig.error() << "\n";
    return kExitUsage;
  }
  // The campaign of one hardware trial, created once everything is ready to fly.
  std::int64_t campaign_id = 0;
  try {
    CampaignSpec spec;
    spec.mission_name = model.name;
    spec.mission_path = mission_path;
    spec.mission_text = loaded.mission_text;
    spec.world = loaded.world_path;
    spec.seed = 0;
    spec.trial_count = 1;
    spec.engine = EngineKindName(setup.engine);
    spec.controller = TrackingControllerName(setup.robot.tracking_controller);
    spec.notes = "hardware: " + hardware_path;
    campaign_id = database->CreateCampaign(spec);
  } catch (const TrialDatabaseError& error) {
    context.err << "sortie run: " << DatabaseErrorText(db_path, error) << "\n";
    return kExitUsage;
  }
  context.out << "sortie run: flying " << model.name << " on " << rig.description()
              << "; Ctrl-C lands and stops\n"
              << std::flush;

  HardwareTrialResult flown;
  const double started = clock.Now();
  LiveTracePrinter live(context.out);
  setup.live_trace = &live;
  {
    g_hardware_stop.store(false);
    g_hardware_signal.store(0);
    const ScopedStopSignals signals(OnHardwareStop);  // SIGINT, SIGTERM: the stop flag
    setup.stop = &g_hardware_stop;
    try {
      flown = RunHardwareTrial(setup, rig.drivers(), clock);
    } catch (const std::exception& error) {
      // Nothing the mission does may leave the vehicle flying: land before reporting.
      rig.autopilot().Land();
      context.err << "sortie run: " << error.what() << "\n";
      return kExitUsage;
    }
  }
  TrialResult& result = flown.result;
  result.wall_time = clock.Now() - started;
  context.out << "hardware trial: "
              << (result.outcome == TrialOutcome::kSuccess ? "success" : "failure");
  if (!result.failure_mode.empty()) context.out << " (" << result.failure_mode << ")";
  context.out << "\n  ended            "
              << (flown.interrupted ? std::string_view("stopped") : TrialEndName(result.end))
              << " in " << result.final_state << " after " << std::fixed << std::setprecision(1)
              << result.sim_time << " s\n";
  if (!result.failure_detail.empty()) {
    context.out << "  detail           " << result.failure_detail << "\n";
  }
  context.out << "  vehicle          "
              << (flown.landed_safely ? "on the ground, disarmed"
                  : flown.overridden  ? "with the pilot"
                                      : "NOT confirmed landed and disarmed")
              << "\n";
  try {
    database->WriteTrial(campaign_id, 0, 0, result);
    database->MarkHardwareTrial(campaign_id, 0,
                                {hardware_path, ReadText(hardware_path), rig.description()});
  } catch (const TrialDatabaseError& error) {
    context.err << "sortie run: " << DatabaseErrorText(db_path, error) << "\n";
    return kExitUsage;
  }
  context.out << "  logged           campaign " << campaign_id << " in " << db_path
              << " (hardware trial)\n";
  if (flown.interrupted) return kExitSignalBase + g_hardware_signal.load();
  return result.outcome == TrialOutcome::kSuccess ? kExitOk : kExitFailure;
}

}  // namespace sortie::app
