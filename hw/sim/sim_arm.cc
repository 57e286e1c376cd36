#include "hw/sim/sim_arm.h"

#include "world/simulation.h"

namespace sortie::hw::sim {
namespace {

ServoModelConfig JointServo(ServoModelConfig servo, double min_angle, double max_angle,
                            double speed_limit) {
  servo.min_angle = min_angle;
  servo.max_angle = max_angle;
  servo.speed_limit = std::min(servo.speed_limit, speed_limit);
  return servo;
}

}  // namespace

SimArm::SimArm(world::Simulation& simulation, SimArmConfig config)
    : simulation_(simulation),
      config_(config),
      servos_{ServoModel(JointServo(config.servo, simulation.world().robot.shoulder_min,
                                    simulation.world().robot.shoulder_max,
                                    simulation.world().robot.joint_speed_limit)),
              ServoModel(JointServo(config.servo, simulation.world().robot.elbow_min,
                                    simulation.world().robot.elbow_max,
                                    simulation.world().robot.joint_speed_limit))},
      powered_(config.powered_at_start) {
  const world::ArmState joints = simulation_.JointState();
  servos_[0].CommandPosition(joints.shoulder);
  servos_[1].CommandPosition(joints.elbow);
  AfterStep();
}

ArmJointState SimArm::State() const { return reported_; }

DriverStatus SimArm::Status() const {
  DriverStatus status;
  status.last_update_s = reported_.time_s;
  return status;
}

CommandResult SimArm::SetPower(bool on) {
  powered_ = on;
  if (!on) {
    const world::ArmState joints = simulation_.JointState();
    servos_[0].CommandPosition(joints.shoulder);
    servos_[1].CommandPosition(joints.elbow);
  }
  return CommandResult::kAccepted;
}

CommandResult SimArm::CommandJointVelocities(const JointVector& rates) {
  if (!powered_) return CommandResult::kRejectedNotPowered;
  if (!rates.allFinite()) return CommandResult::kRejectedInvalid;
  for (int i = 0; i < kArmJointCount; ++i) servos_[i].CommandVelocity(rates[i]);
  reported_.at_target = false;
  return CommandResult::kAccepted;
}

CommandResult SimArm::CommandJointPositions(const JointVector& angles) {
  if (!powered_) return CommandResult::kRejectedNotPowered;
  if (!angles.allFinite()) return CommandResult::kRejectedInvalid;
  for (int i = 0; i < kArmJointCount; ++i) servos_[i].CommandPosition(angles[i]);
  reported_.at_target =
      servos_[0].AtTarget(reported_.angles.x()) && servos_[1].AtTarget(reported_.angles.y());
  return CommandResult::kAccepted;
}

CommandResult SimArm::Fold(ArmFoldPose pose) { return CommandJointPositions(FoldPoseAngles(pose)); }

JointVector SimArm::FoldPoseAngles(ArmFoldPose pose) const {
  switch (pose) {
    case ArmFoldPose::kFolded:
      return config_.folded;
    case ArmFoldPose::kFoldedRight:
      return config_.folded_right;
    case ArmFoldPose::kExtended:
      return config_.extended;
  }
  return config_.folded;
}

void SimArm::BeforeStep() {
  const world::ArmState joints = simulation_.JointState();
  if (!powered_) {
    simulation_.SetJointVelocities(0.0, 0.0);
    return;
  }
  simulation_.SetJointVelocities(servos_[0].Rate(joints.shoulder), servos_[1].Rate(joints.elbow));
}

void SimArm::AfterStep() {
  const world::ArmState joints = simulation_.JointState();
  reported_.time_s = simulation_.time();
  reported_.angles = JointVector(joints.shoulder, joints.elbow);
  reported_.rates = JointVector(joints.shoulder_rate, joints.elbow_rate);
  reported_.powered = powered_;
  reported_.at_target = servos_[0].AtTarget(joints.shoulder) && servos_[1].AtTarget(joints.elbow);
}

}  // namespace sortie::hw::sim
