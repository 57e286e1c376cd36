// One trial flown on hardware (`sortie run MISSION --hardware robot.toml`, issue 18): the checked
// mission's engine and the robot system on the drivers of the hardware configuration, paced by a
// wall clock. Like the simulated runner (app/trials/trial_runner.h) it knows no task, state or
// event by name: it starts the engine, feeds the operator script and the console, and stops the
// trial; which event a pilot's override posts is the configuration's choice (`override_event`).
//
// Mission time is the clock's time (seconds). The loop runs the robot system's connectors at
// RobotSystemConfig::control_rate_hz and the machine's tick at the mission's tick rate; between
// them it waits on the autopilot's link (never longer than the next deadline), so telemetry is
// read as soon as it arrives. A late tick is run once, never replayed.
//
// The trial stops as a simulated one does (a final state, landed in the initial state after
// flying, resting in a safe state with nothing to come unless an operator is live, out of time),
// or when `stop` is set (Ctrl-C). Every stop while airborne ends in a safe state: on `stop` the
// mission's abort event (if it declares one) is posted and given `abort_grace_s` to reach a safe
// state; then the driver is told to land (AUTO_LAND, disarm on the ground) and the runner waits at
// most `land_timeout_s` for the vehicle to be on the ground and disarmed. After a pilot's override
// sortie commands nothing: the pilot has the vehicle, and the trial ends on the ground or on stop.
//
// A link lost for link_loss_limit_s also ends the trial (failure mode `link_lost`): sortie can
// command nothing, and the vehicle's own failsafe has it.
//
// What happened is a TrialResult as in simulation, with the driver's link records (ACKs,
// refusals, STATUSTEXT, overrides, link events) and the safe-state steps as trace notes. A
// failure's detail names the vehicle's first refusal (arming, mode), if any. Packages
// cannot be observed on hardware: the picks come from the behaviours' notes (PicksFromTrace) and
// none is counted placed; a mission that declares outcomes gets its verdict from them.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "app/robot/robot_system.h"
#include "app/trials/engine_registry.h"
#include "app/trials/trial_result.h"
#include "dsl/event_script.h"
#include "dsl/interpreter.h"
#include "dsl/mission_model.h"
#include "dsl/vocabulary.h"
#include "hw/mavlink/clock.h"
#include "hw/mavlink/mavlink_autopilot.h"
#include "world/world_file.h"

namespace octomap {
class OcTree;
}

namespace sortie::app {

// The drivers a hardware trial flies with. The autopilot is also the pose source (its estimator's
// local position). `poll` reads the other devices once per loop (may be empty).
struct HardwareDrivers {
  hw::mavlink::MavlinkAutopilot* autopilot = nullptr;
  hw::Arm* arm = nullptr;
  hw::Gripper* gripper = nullptr;
  hw::Tracker* tracker = nullptr;
  std::function<void(double now)> poll;
};

// What a live watcher (the console, --monitor) sees after each tick, on the runner's thread.
struct HardwareTick {
  double time = 0.0;
  const dsl::Engine& engine;
  const RobotSystem& robot;
  const HardwareDrivers& drivers;
};

class HardwareTrialWatcher {
 public:
  virtual ~HardwareTrialWatcher() = default;
  virtual void Attach(dsl::Engine& engine) = 0;  // before Engine::Start
  virtual void OnTick(const HardwareTick& tick) = 0;
};

struct HardwareTrialSetup {
  const dsl::MissionModel* model = nullptr;
  const dsl::Vocabulary* vocabulary = nullptr;
  world::WorldDescription world;                  // the map the behaviours plan in
  std::shared_ptr<const octomap::OcTree> octree;  // may be null
  EngineKind engine = EngineKind::kInterpreter;
  dsl::EventScript operator_script;
  RobotSystemConfig robot;
  double max_time = 900.0;        // s of mission time before the trial times out
  double safe_wait_limit = 20.0;  // s resting in a safe non-initial state with nothing to come
  int override_event = -1;        // the mission's event posted on a pilot override (-1: none)
  const std::atomic<bool>* stop = nullptr;  // set asynchronously (SIGINT); may be null
  double abort_grace_s = 3.0;    // after stop: time for the abort event to reach a safe state
  double land_timeout_s = 60.0;  // after stop (or an airborne end): time to land and disarm
  // The vehicle's heartbeat lost this long (after the trial started): the trial ends, failure
  // mode `link_lost`; the vehicle is left to its own data-link-loss failsafe.
  double link_loss_limit_s = 5.0;
  HardwareTrialWatcher* watcher = nullptr;  // not owned; its operator is live (no safe-wait end)
  dsl::TraceSink* live_trace = nullptr;     // not owned; every trace record as it happens
};

struct HardwareTrialResult {
  TrialResult result;
  bool interrupted = false;   // `stop` ended it
  bool overridden = false;    // a pilot took over
  bool link_lost = false;     // the vehicle's heartbeat was lost for link_loss_limit_s
  bool landed_safely = true;  // on the ground and disarmed at the end (or a pilot has it)
};

// Throws sortie::InputError (base/check.h) for an engine the mission cannot run (msm not compiled
// in) and MissingBehaviourError for a behaviour without definition.
HardwareTrialResult RunHardwareTrial(const HardwareTrialSetup& setup, HardwareDrivers& drivers,
                                     const hw::mavlink::Clock& clock);

// The driver's link record as a trace note: event "autopilot_<kind>" (autopilot_command_ack,
// autopilot_override, ...), detail the record's text, prefixed "refused: " for a refusal.
dsl::TraceRecord LinkRecordNote(const hw::mavlink::LinkRecord& record);

}  // namespace sortie::app
