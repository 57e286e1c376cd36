// The simulated magnetic gripper over world::Simulation: Grip engages the magnets (the world
// attaches a plate within 3 cm parallel / 2 cm perpendicular), Release lets go, and the contact
// switch reports an attached plate. Two fault hooks: a failed hold (the magnets let the package
// go while the gripper still reports engaged, until the next Release) and a stuck switch.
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

  // Fault hooks.
  void FailHold() { hold_failed_ = true; }
  void set_stuck_switch(std::optional<bool> value) { stuck_switch_ = value; }

 private:
  world::Simulation& simulation_;
  bool engaged_ = false;
  bool hold_failed_ = false;
  std::optional<bool> stuck_switch_;
  GripperReading reported_;
};

}  // namespace sortie::hw::sim
