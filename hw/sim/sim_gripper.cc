#include "hw/sim/sim_gripper.h"

#include "world/simulation.h"

namespace sortie::hw::sim {

SimGripper::SimGripper(world::Simulation& simulation) : simulation_(simulation) {
  engaged_ = simulation_.Gripper().engaged;
  AfterStep();
}

GripperReading SimGripper::State() const { return reported_; }

DriverStatus SimGripper::Status() const {
  DriverStatus status;
  status.last_update_s = reported_.time_s;
  return status;
}

CommandResult SimGripper::Grip() {
  engaged_ = true;
  return CommandResult::kAccepted;
}

CommandResult SimGripper::Release() {
  engaged_ = false;
  return CommandResult::kAccepted;
}

void SimGripper::BeforeStep() { simulation_.SetGripperEngaged(engaged_); }

void SimGripper::AfterStep() {
  reported_.time_s = simulation_.time();
  reported_.engaged = engaged_;
  reported_.contact = stuck_switch_.value_or(simulation_.Gripper().switch_pressed);
}

}  // namespace sortie::hw::sim
