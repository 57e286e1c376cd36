// The simulated magnetic gripper over world::Simulation: Grip engages the magnets (the world
// attaches a plate within 3 cm parallel / 2 cm perpendicular), Release lets go, and the contact
// switch reports what the world's switch reads (with the plant's magnet: a plate flush against
// the face, its own sensor). Fault hook: a stuck switch. (A weakened magnet is the world's
// holding force, set by SimHardware.)
#pragma once

#include <optional>

#include "hw/gripper.h"

namespace sortie::world {
class Simulation;
}

namespace sortie::hw::sim {

class SimGripper final : public Gripper {
 public:
  explicit SimGripper(world::Simulation& simulation);

  GripperReading State() const override;
  DriverStatus Status() const override;
  CommandResult Grip() override;
  CommandResult Release() override;

  void BeforeStep();
  void AfterStep();

  // Fault hook.
  void set_stuck_switch(std::optional<bool> value) { stuck_switch_ = value; }

 private:
  world::Simulation& simulation_;
  bool engaged_ = false;
  std::optional<bool> stuck_switch_;
  GripperReading reported_;
};

}  // namespace sortie::hw::sim
