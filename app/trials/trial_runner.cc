#include "app/trials/trial_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "app/behaviours/behaviour_library.h"
#include "app/trials/diagnosis_observer.h"
#include "app/trials/pick_observer.h"
#include "app/trials/sample_recorder.h"
#include "app/trials/trial_verdict.h"
#include "base/check.h"
#include "dsl/clock.h"
#include "world/collision_world.h"

namespace sortie::app {

TrialResult RunTrial(const TrialSetup& setup, std::uint64_t seed) {
  SORTIE_CHECK(setup.model != nullptr && setup.vocabulary != nullptr,
               "RunTrial: no mission model or vocabulary");
  const dsl::MissionModel& model = *setup.model;

  hw::sim::SimHardware hardware(setup.world, seed, setup.hardware, setup.faults);
  const world::CollisionWorld collision(setup.world, setup.octree);
  RobotSystem robot(hardware.autopilot(), hardware.arm(), hardware.gripper(),
                    hardware.motion_capture(), hardware.tracker(), setup.world.robot, setup.robot);

  dsl::ManualClock clock(hardware.time());
  TrialTraceBuffer trace;
  robot.Update(hardware.time());
  BehaviourLibrary library(model, *setup.vocabulary, robot, setup.world, &collision, clock, &trace);
  std::string error;
  std::unique_ptr<dsl::Engine> engine = MakeEngine(setup.engine, model, library, clock, &error);
  SORTIE_CHECK_INPUT(engine != nullptr, error);  // e.g. --engine msm for a mission not compiled in
  engine->AddSink(trace);
  dsl::EventScriptRunner operator_script(setup.operator_script, *engine);
  engine->AddSink(operator_script);
  if (setup.watcher != nullptr) setup.watcher->Attach(*engine);
  engine->Start();
  // Pacing only: the wall clock decides when a tick runs, never what it computes.
  const auto wall_start = std::chrono::steady_clock::now();
  const double sim_start = hardware.time();

  const double step = hardware.simulation().time_step();
  const auto every = [step](double rate_hz) {
    return std::max<std::int64_t>(1, std::llround(1.0 / (rate_hz * step)));
  };
  const std::int64_t control_every = every(setup.robot.control_rate_hz);
  const std::int64_t tick_every = every(model.tick_hz);
  std::unique_ptr<SampleRecorder> samples;
  if (setup.sample_rate_hz > 0.0) {
    samples = std::make_unique<SampleRecorder>(setup.sample_rate_hz, step, setup.world);
  }

  int last_state = engine->state();
  bool flew = false;
  // For the diagnosis: each time the robot saw a driver stop responding, and whether it came
  // back; and when the world had a plate against the gripper face.
  DriverHealthObserver health;
  PlateContactObserver plate;
  double safe_since = 0.0;
  TrialEnding ending;

  for (std::int64_t n = 1;; ++n) {
    hardware.Step();
    plate.Observe(hardware.simulation());
    const double now = hardware.time();
    clock.Set(now);
    if (n % control_every == 0) robot.Update(now);
    if (samples && samples->Due(n)) samples->Record(now, robot, hardware);
    if (n % tick_every != 0) continue;

    if (setup.realtime_factor > 0.0) {
      std::this_thread::sleep_until(
          wall_start +
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              std::chrono::duration<double>((now - sim_start) / setup.realtime_factor)));
    }
    operator_script.Poll(now);
    if (engine->state() != last_state) {
      last_state = engine->state();
      safe_since = now;
    }
    engine->Tick();
    if (setup.watcher != nullptr) {
      setup.watcher->OnTick(TrialTick{now, *engine, robot, hardware, setup.world});
    }

    const hw::AutopilotState autopilot = hardware.autopilot().State();
    flew = flew || autopilot.mode != hw::FlightMode::kLanded;
    if (flew) {
      health.Observe(kCameraDriver, hardware.tracker().Status(), now);
      health.Observe(kMotionCaptureDriver, hardware.motion_capture().Status(), now);
    }
    const int state = engine->state();
    if (hardware.simulation().Crash().crashed) {
      ending.end = TrialEnd::kCrash;
      break;
    }
    if (engine->finished()) {
      ending.end = TrialEnd::kFinal;
      break;
    }
    if (flew && state == model.initial_state && autopilot.mode == hw::FlightMode::kLanded) {
      ending.end = TrialEnd::kLanded;
      break;
    }
    const bool operator_pending = operator_script.pending() > 0;
    if (flew && !operator_pending && state != model.initial_state && model.states[state].is_safe &&
        now - safe_since >= setup.safe_wait_limit) {
      ending.end = TrialEnd::kSafeWait;
      break;
    }
    if (now >= setup.max_sim_time) {
      ending.end = TrialEnd::kTimeout;
      break;
    }
  }
  ending.final_state = engine->state();
  ending.crash = hardware.simulation().Crash();

  TrialResult result;
  result.end = ending.end;
  result.sim_time = hardware.time();
  result.tracking = robot.tracking_metrics();
  result.picking_tracking = robot.TrackingMetricsDuring(PickingIntervals(trace.records()));
  result.trackers = robot.tracker_usage();
  result.final_state = engine->state_name();
  if (samples) result.samples = samples->Finish();
  // The injected faults, kept beside the diagnosis (never read by it).
  for (const hw::sim::FaultRecord& fault : hardware.faults().Log()) {
    if (fault.started) {
      result.faults_injected.push_back({std::string(hw::sim::FaultName(fault.kind)), fault.time_s,
                                        fault.detail, fault.took_effect,
                                        fault.took_effect ? fault.effect_time_s : 0.0,
                                        fault.took_effect ? fault.effect : std::string()});
    }
  }
  // The observers: package bookkeeping from the trace and the world, then the verdict.
  const PackageTally packages =
      ObservePackages(trace.records(), setup.world, hardware.simulation(), plate.contacts());
  RecordPackages(packages, &result);
  // The verdict: the mission's declared outcome, its `success when` conditions over the world
  // (ObservedGuard) and the behaviours, then the diagnosed cause of a failure it cannot name.
  const auto call_holds = [&library, &packages](const dsl::BehaviourCall& call) {
    if (const std::optional<bool> observed = ObservedGuard(call, packages)) return *observed;
    return library.EvaluateGuard(call, {});
  };
  MissionVerdict(model, ending, call_holds, &result);
  // A failure the mission cannot name takes the cause diagnosed from what was observed.
  AttachDiagnosis(DiagnoseFailure(ObserveDiagnosis(trace.records(), packages, health, plate,
                                                   setup.world, hardware.simulation())),
                  &result);
  if (setup.keep_trace) {
    result.trace = trace.Take();
    // Engine records and behaviour notes interleave in the order they happened.
    for (std::size_t i = 0; i < result.trace.size(); ++i) result.trace[i].sequence = i;
  }
  return result;
}

}  // namespace sortie::app
