// A live watcher of one simulated trial (`sortie run --monitor`, app/cli/console_watcher.h): the
// runner hands it the engine before the start and a view of the trial after every tick of the
// state machine, on the engine thread. A watcher observes; the only way it may change the trial
// is by posting operator events to the engine (thread-safe), as an operator would.
#pragma once

#include "app/robot/robot_system.h"
#include "dsl/interpreter.h"
#include "hw/sim/sim_hardware.h"
#include "world/world_file.h"

namespace sortie::app {

struct TrialTick {
  double time = 0.0;  // mission clock, s
  const dsl::Engine& engine;
  const RobotSystem& robot;
  hw::sim::SimHardware& hardware;
  const world::WorldDescription& world;
};

class TrialWatcher {
 public:
  virtual ~TrialWatcher() = default;
  // Before Engine::Start: add sinks (Engine::AddSink), start serving.
  virtual void Attach(dsl::Engine& engine) = 0;
  // After each Engine::Tick.
  virtual void OnTick(const TrialTick& tick) = 0;
};

}  // namespace sortie::app
