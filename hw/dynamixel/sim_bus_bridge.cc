#include "hw/dynamixel/sim_bus_bridge.h"

#include <cmath>

#include "hw/dynamixel/control_table.h"

namespace sortie::hw::dynamixel {

SimBusBridge::SimBusBridge(SimServoBus& bus, Arm& arm, Gripper* gripper, ArmGripperConfig config)
    : bus_(bus), arm_(arm), gripper_(gripper), config_(std::move(config)) {}

std::int32_t SimBusBridge::AngleToPulse(int joint, double angle_rad) const {
  const JointServoConfig& servo = config_.arm.joints[joint];
  return servo.zero_pulse + static_cast<std::int32_t>(std::lround(servo.direction * angle_rad /
                                                                  xseries::kRadiansPerPulse));
}

double SimBusBridge::PulseToAngle(int joint, std::int32_t pulse) const {
  const JointServoConfig& servo = config_.arm.joints[joint];
  return servo.direction * (pulse - servo.zero_pulse) * xseries::kRadiansPerPulse;
}

void SimBusBridge::AddServos() {
  const ArmJointState state = arm_.State();
  for (int j = 0; j < kArmJointCount; ++j) {
    bus_.AddServo({config_.arm.joints[j].id, xseries::kXm430W350ModelNumber,
                   AngleToPulse(j, state.angles[j])});
  }
  const GripperConfig& gripper = config_.gripper;
  if (gripper.magnet == MagnetOutput::kServo) {
    bus_.AddServo({gripper.servo_id, xseries::kXm430W350ModelNumber, xseries::kCenterPulse});
  }
  if (gripper.contact == ContactInput::kServoPort &&
      !(gripper.magnet == MagnetOutput::kServo && gripper.contact_servo_id == gripper.servo_id)) {
    bus_.AddServo(
        {gripper.contact_servo_id, xseries::kXm430W350ModelNumber, xseries::kCenterPulse});
  }
}

void SimBusBridge::Step() {
  // Driver -> arm.
  bool powered = true;
  for (int j = 0; j < kArmJointCount; ++j)
    powered = powered && bus_.TorqueEnabled(config_.arm.joints[j].id);
  if (powered != forwarded_.powered) {
    arm_.SetPower(powered);
    forwarded_.powered = powered;
    forwarded_.mode = -1;  // re-send the goal after power comes back
  }
  const std::uint8_t first = config_.arm.joints[0].id;
  const int mode = static_cast<int>(bus_.Register(first, xseries::kOperatingMode.address, 1));
  if (powered) {
    std::uint32_t positions[kArmJointCount];
    std::uint32_t velocities[kArmJointCount];
    bool changed = mode != forwarded_.mode;
    for (int j = 0; j < kArmJointCount; ++j) {
      const std::uint8_t id = config_.arm.joints[j].id;
      positions[j] = bus_.Register(id, xseries::kGoalPosition.address, 4);
      velocities[j] = bus_.Register(id, xseries::kGoalVelocity.address, 4);
      changed =
          changed ||
          (mode == xseries::kPositionControlMode && positions[j] != forwarded_.goal_position[j]) ||
          (mode == xseries::kVelocityControlMode && velocities[j] != forwarded_.goal_velocity[j]);
    }
    if (changed) {
      JointVector command;
      for (int j = 0; j < kArmJointCount; ++j) {
        if (mode == xseries::kVelocityControlMode) {
          command[j] = config_.arm.joints[j].direction * static_cast<std::int32_t>(velocities[j]) *
                       xseries::kRadiansPerSecondPerVelocityUnit;
        } else {
          command[j] = PulseToAngle(j, static_cast<std::int32_t>(positions[j]));
        }
        forwarded_.goal_position[j] = positions[j];
        forwarded_.goal_velocity[j] = velocities[j];
      }
      if (mode == xseries::kVelocityControlMode) {
        arm_.CommandJointVelocities(command);
      } else {
        arm_.CommandJointPositions(command);
      }
      forwarded_.mode = mode;
    }
  }
  // Arm -> bus.
  const ArmJointState state = arm_.State();
  for (int j = 0; j < kArmJointCount; ++j) {
    const JointServoConfig& servo = config_.arm.joints[j];
    bus_.SetPresentPulse(servo.id, AngleToPulse(j, state.angles[j]));
    bus_.SetRegister(
        servo.id, xseries::kPresentVelocity.address, 4,
        static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(
            servo.direction * state.rates[j] / xseries::kRadiansPerSecondPerVelocityUnit))));
  }
  if (gripper_ == nullptr) return;
  const GripperConfig& gripper = config_.gripper;
  if (gripper.magnet == MagnetOutput::kServo && bus_.TorqueEnabled(gripper.servo_id)) {
    const auto goal = static_cast<std::int32_t>(
        bus_.Register(gripper.servo_id, xseries::kGoalPosition.address, 4));
    const double angle = (goal - xseries::kCenterPulse) * xseries::kRadiansPerPulse;
    const int engaged =
        std::abs(angle - gripper.engaged_angle_rad) < std::abs(angle - gripper.released_angle_rad)
            ? 1
            : 0;
    if (engaged != forwarded_.magnet) {
      if (engaged == 1) {
        gripper_->Grip();
      } else {
        gripper_->Release();
      }
      forwarded_.magnet = engaged;
    }
    bus_.SetPresentPulse(gripper.servo_id, goal);
  }
  if (gripper.contact == ContactInput::kServoPort) {
    const bool contact = gripper_->State().contact;
    bus_.SetExternalPortInput(gripper.contact_servo_id, gripper.contact_port,
                              gripper.contact_active_low ? !contact : contact);
  }
}

}  // namespace sortie::hw::dynamixel
