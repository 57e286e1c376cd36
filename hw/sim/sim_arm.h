// The simulated 2-DOF arm over world::Simulation: each joint a ServoModel (speed limit 0.7 rad/s,
// proportional position loop) whose rate command drives the Bullet hinge motor. Joint limits come
// from the world's RobotDescription. Units and angle conventions as hw/arm.h.
//
// Powering off stops the joints where they are (the simulation has no limp joint; see the
// report of issue 7). SimHardware calls BeforeStep() and AfterStep() around every world step.
#pragma once

#include <array>

#include "hw/arm.h"
#include "hw/sim/servo_model.h"

namespace sortie::world {
class Simulation;
}

namespace sortie::hw::sim {

struct SimArmConfig {
  ServoModelConfig servo;  // limits are overwritten from the robot description
  bool powered_at_start = true;
  // Fold poses (shoulder, elbow), rad. Folded: upper arm raised, forearm pointing up ahead of the
  // rotors, clear of the ground for take-off and landing (it crosses the lower part of the camera
  // view). Folded right: upper arm down, forearm forward under the nose, below the camera's field
  // of view (flight only: it reaches below the landing gear). Extended: reaching forward and down
  // to a package's plate.
  JointVector folded{-0.6, -0.97};
  JointVector folded_right{1.2, -1.2};
  JointVector extended{0.5, -0.5};
};

class SimArm final : public Arm {
 public:
  SimArm(world::Simulation& simulation, SimArmConfig config);

  ArmJointState State() const override;
  DriverStatus Status() const override;
  CommandResult SetPower(bool on) override;
  CommandResult CommandJointVelocities(const JointVector& rates) override;
  CommandResult CommandJointPositions(const JointVector& angles) override;
  CommandResult Fold(ArmFoldPose pose) override;
  JointVector FoldPoseAngles(ArmFoldPose pose) const override;

  void BeforeStep();
  void AfterStep();

 private:
  world::Simulation& simulation_;
  SimArmConfig config_;
  std::array<ServoModel, kArmJointCount> servos_;
  bool powered_;
  ArmJointState reported_;
};

}  // namespace sortie::hw::sim
