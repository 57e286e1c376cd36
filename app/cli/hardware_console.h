// `sortie run --hardware robot.toml --monitor [ADDR:]PORT` (issue 20 on hardware): the live
// console of a hardware trial, the same page and Foxglove channels as a simulated run's
// (app/cli/console_watcher.h). The feed comes from the robot system and the real drivers; the
// scene holds the robot and the world's shelf slots (where packages are is not observable on
// hardware, so none is drawn). Operator events posted from the console reach the engine exactly
// as in simulation.
#pragma once

#include <iosfwd>

#include "app/cli/console_watcher.h"
#include "app/hardware/hardware_trial.h"
#include "world/world_file.h"

namespace sortie::app {

class HardwareConsoleWatcher final : public HardwareTrialWatcher {
 public:
  HardwareConsoleWatcher(MonitorAddress address, const dsl::MissionModel& model,
                         const dsl::Vocabulary& vocabulary, const world::WorldDescription& world,
                         std::ostream& out, std::ostream& err);
  // Throws std::invalid_argument when the console cannot listen.
  void Attach(dsl::Engine& engine) override { console_.Attach(engine); }
  void OnTick(const HardwareTick& tick) override;

 private:
  ConsoleWatcher console_;
  const world::WorldDescription& world_;
};

}  // namespace sortie::app
