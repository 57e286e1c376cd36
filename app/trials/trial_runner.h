// One simulated trial: a checked mission flown on the Bullet world by the robot system, with the
// trial's seeded faults. The runner knows no task, state or event by name: it starts the engine,
// drives the clock, feeds the operator script it is given, stops the trial and hands what
// happened to the observers (app/trials/pick_observer.h, app/trials/trial_verdict.h).
//
// A trial stops when the mission reaches a final state, lands in its initial state after flying,
// rests in one of the mission's `safe state`s (other than the initial one) for safe_wait_limit
// with no operator event left to come, crashes, or runs out of simulated time.
// Everything is driven by simulated time. Nothing sleeps unless `realtime_factor` asks the run
// to keep pace with the wall clock, which changes when things happen on the wall clock only:
// the result and the trace are the same (tests/app/trials/trial_pacing_test.cc).
//
// Rates: physics at the world's step (1 kHz), the robot system's connectors at
// RobotSystemConfig::control_rate_hz, the state machine's internal actions at the mission's tick.
//
// Determinism: the result (trace included) depends only on the setup and the seed.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/robot/robot_system.h"
#include "app/trials/engine_registry.h"
#include "app/trials/trial_result.h"
#include "app/trials/trial_watcher.h"
#include "dsl/event_script.h"
#include "dsl/mission_model.h"
#include "dsl/vocabulary.h"
#include "hw/sim/fault_scenario.h"
#include "hw/sim/sim_hardware.h"
#include "world/world_file.h"

namespace octomap {
class OcTree;
}

namespace sortie::app {

struct TrialSetup {
  const dsl::MissionModel* model = nullptr;
  const dsl::Vocabulary* vocabulary = nullptr;
  world::WorldDescription world;
  std::shared_ptr<const octomap::OcTree> octree;  // may be null
  hw::sim::FaultScenario faults;                  // empty: no injection
  EngineKind engine = EngineKind::kInterpreter;
  // The unattended operator: sent as given (empty: no operator event at all). Which script a
  // run uses is the command's choice (app/cli/run_support.h, UnattendedOperatorScript).
  dsl::EventScript operator_script;
  double max_sim_time = 900.0;    // s of simulated time before the trial times out
  double safe_wait_limit = 20.0;  // s resting in a safe non-initial state with nothing to come
  RobotSystemConfig robot;
  hw::sim::SimHardwareConfig hardware;
  bool keep_trace = true;  // copy the engine's trace into the result
  // `--realtime [FACTOR]`: > 0 paces the trial so that simulated time runs FACTOR times as fast
  // as the wall clock (1: real time); 0: as fast as the machine goes.
  double realtime_factor = 0.0;
  TrialWatcher* watcher = nullptr;  // not owned; e.g. the live console (--monitor)
};

// Throws sortie::InputError (base/check.h) for a setup the user's choices cannot run (msm asked
// for a mission not compiled in), MissingBehaviourError for a behaviour without definition, and
// FaultScenarioError for faults the world cannot produce. No model is a programming error.
TrialResult RunTrial(const TrialSetup& setup, std::uint64_t seed);

}  // namespace sortie::app
