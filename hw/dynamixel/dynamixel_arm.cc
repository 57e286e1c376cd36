#include "hw/dynamixel/dynamixel_arm.h"

#include <algorithm>
#include <cmath>

#include "hw/dynamixel/control_table.h"

namespace sortie::hw::dynamixel {
namespace {

constexpr const char* kJointNames[kArmJointCount] = {"shoulder", "elbow"};

std::int32_t Signed(std::uint32_t value) { return static_cast<std::int32_t>(value); }

std::int32_t VelocityUnits(double rate_rad_s) {
  return static_cast<std::int32_t>(
      std::lround(rate_rad_s / xseries::kRadiansPerSecondPerVelocityUnit));
}

}  // namespace

DynamixelArm::DynamixelArm(ServoBus& bus, ArmConfig config)
    : bus_(bus), config_(std::move(config)) {
  static constexpr const char* kConditionText[kConditionCount] = {
      "not answering",
      "bad replies (timeouts or CRC errors)",
      "overload",
      "overheating",
      "electrical shock",
      "motor encoder error",
      "input voltage error",
      "wrong model (not an X-series servo)",
      "refused the setup writes"};
  for (int j = 0; j < kArmJointCount; ++j) {
    ids_[j] = config_.joints[j].id;
    for (int c = 0; c < kConditionCount; ++c) {
      joints_[j].reasons[c] = std::string(kJointNames[j]) + " servo (ID " +
                              std::to_string(ids_[j]) + "): " + kConditionText[c];
    }
  }
}

std::int32_t DynamixelArm::AngleToPulse(int joint, double angle_rad) const {
  const JointServoConfig& servo = config_.joints[joint];
  return servo.zero_pulse + static_cast<std::int32_t>(std::lround(servo.direction * angle_rad /
                                                                  xseries::kRadiansPerPulse));
}

double DynamixelArm::PulseToAngle(int joint, std::int32_t pulse) const {
  const JointServoConfig& servo = config_.joints[joint];
  return servo.direction * (pulse - servo.zero_pulse) * xseries::kRadiansPerPulse;
}

bool DynamixelArm::WriteEach(ControlItem item, std::uint32_t value) {
  bool all_ok = true;
  for (int j = 0; j < kArmJointCount; ++j) {
    const Reply reply = bus_.Write(ids_[j], item.address, LittleEndian(value, item.size));
    if (!reply.ok()) all_ok = false;
  }
  return all_ok;
}

DriverStatus DynamixelArm::Connect(double now_s) {
  connected_ = false;
  mode_ = Mode::kNone;
  for (int j = 0; j < kArmJointCount; ++j) {
    JointRuntime& joint = joints_[j];
    joint = JointRuntime{0, joint.last_update_s, 0, false, kOverload, joint.reasons};
    // A ping lost to a busy bus or a late servo is asked again (kConnectPingAttempts in all);
    // a servo that answers, whatever it answers, is not.
    Reply ping = bus_.Ping(ids_[j]);
    for (int attempt = 1;
         attempt < kConnectPingAttempts && !ping.ok() &&
         (ping.result == ExchangeResult::kTimeout || ping.result == ExchangeResult::kCrcMismatch);
         ++attempt) {
      ping = bus_.Ping(ids_[j]);
    }
    if (!ping.ok()) {
      joint.missed_polls = config_.missed_polls_for_not_responding;
      return Status();
    }
    const std::uint32_t model = FromLittleEndian(std::span(ping.data).first(2));
    if (model != xseries::kXm430W350ModelNumber) {
      joint.fault = true;
      joint.fault_condition = kWrongModel;
      return Status();
    }
    // Limits are EEPROM items: the torque must be off.
    const JointServoConfig& servo = config_.joints[j];
    const std::int32_t low =
        std::min(AngleToPulse(j, servo.min_angle_rad), AngleToPulse(j, servo.max_angle_rad));
    const std::int32_t high =
        std::max(AngleToPulse(j, servo.min_angle_rad), AngleToPulse(j, servo.max_angle_rad));
    const std::pair<ControlItem, std::uint32_t> setup[] = {
        {xseries::kTorqueEnable, 0},
        {xseries::kOperatingMode, xseries::kPositionControlMode},
        {xseries::kMinPositionLimit, static_cast<std::uint32_t>(std::max(low, 0))},
        {xseries::kMaxPositionLimit, static_cast<std::uint32_t>(std::min(high, 4095))},
        {xseries::kVelocityLimit,
         static_cast<std::uint32_t>(std::max(VelocityUnits(servo.max_velocity_rad_s), 1))},
    };
    for (const auto& [item, value] : setup) {
      const Reply reply = bus_.Write(ids_[j], item.address, LittleEndian(value, item.size));
      if (!reply.ok()) {
        joint.fault = true;
        joint.fault_condition = kRefusedSetup;
        return Status();
      }
    }
  }
  mode_ = Mode::kPosition;
  connected_ = true;
  powered_ = false;
  Poll(now_s);
  target_ = state_.angles;
  if (config_.powered_at_start) SetPower(true);
  return Status();
}

void DynamixelArm::LatchHardwareError(int joint, std::uint8_t bits) {
  JointRuntime& runtime = joints_[joint];
  runtime.hardware_error = bits;
  // The most severe condition first when several bits are set.
  const std::pair<std::uint8_t, Condition> order[] = {
      {xseries::kOverloadErrorBit, kOverload},
      {xseries::kOverheatingErrorBit, kOverheating},
      {xseries::kElectricalShockErrorBit, kElectricalShock},
      {xseries::kMotorEncoderErrorBit, kMotorEncoder},
      {xseries::kInputVoltageErrorBit, kInputVoltage}};
  for (const auto& [bit, condition] : order) {
    if ((bits & bit) != 0) {
      runtime.fault = true;
      runtime.fault_condition = condition;
      return;
    }
  }
}

void DynamixelArm::Poll(double now_s) {
  state_.time_s = now_s;
  const std::vector<Reply> replies =
      bus_.SyncRead(xseries::kPresentVelocityAndPosition.address,
                    xseries::kPresentVelocityAndPosition.size, std::span<const std::uint8_t>(ids_));
  for (int j = 0; j < kArmJointCount; ++j) {
    const Reply& reply = replies[j];
    JointRuntime& joint = joints_[j];
    if (reply.result == ExchangeResult::kTimeout || reply.result == ExchangeResult::kCrcMismatch ||
        reply.result == ExchangeResult::kWrongAnswer ||
        reply.result == ExchangeResult::kPortError) {
      ++joint.missed_polls;
      continue;
    }
    joint.missed_polls = 0;
    if (reply.ok()) {
      const std::span<const std::uint8_t> data(reply.data);
      const std::int32_t velocity = Signed(FromLittleEndian(data.first(4)));
      const std::int32_t pulse = Signed(FromLittleEndian(data.subspan(4, 4)));
      state_.angles[j] = PulseToAngle(j, pulse);
      state_.rates[j] =
          config_.joints[j].direction * velocity * xseries::kRadiansPerSecondPerVelocityUnit;
      joint.last_update_s = now_s;
    }
    if (reply.alert) {
      const Reply error = bus_.Read(ids_[j], xseries::kHardwareErrorStatus.address,
                                    xseries::kHardwareErrorStatus.size);
      if (error.ok()) LatchHardwareError(j, error.data[0]);
    }
  }
  state_.powered = powered_ && !joints_[0].fault && !joints_[1].fault;
  if (mode_ == Mode::kVelocity) {
    // Velocity Control Mode ignores the position limits: stop a joint that leaves them.
    bool stop = false;
    JointVector rates = commanded_rates_;
    for (int j = 0; j < kArmJointCount; ++j) {
      const JointServoConfig& servo = config_.joints[j];
      if ((state_.angles[j] >= servo.max_angle_rad && rates[j] > 0.0) ||
          (state_.angles[j] <= servo.min_angle_rad && rates[j] < 0.0)) {
        rates[j] = 0.0;
        stop = true;
      }
    }
    if (stop && state_.powered) CommandJointVelocities(rates);
    state_.at_target = false;
  } else {
    state_.at_target =
        mode_ == Mode::kPosition && state_.powered &&
        ((state_.angles - target_).cwiseAbs().maxCoeff() <= config_.position_tolerance_rad);
  }
}

DriverStatus DynamixelArm::Status() const {
  DriverStatus status;
  status.last_update_s = std::min(joints_[0].last_update_s, joints_[1].last_update_s);
  for (int j = 0; j < kArmJointCount; ++j) {
    if (joints_[j].fault) {
      status.health = DriverHealth::kFault;
      status.reason = joints_[j].reasons[joints_[j].fault_condition];
      return status;
    }
  }
  for (int j = 0; j < kArmJointCount; ++j) {
    if (joints_[j].missed_polls >= config_.missed_polls_for_not_responding) {
      status.health = DriverHealth::kNotResponding;
      status.reason = joints_[j].reasons[kNotAnswering];
      return status;
    }
  }
  for (int j = 0; j < kArmJointCount; ++j) {
    if (joints_[j].missed_polls > 0) {
      status.health = DriverHealth::kDegraded;
      status.reason = joints_[j].reasons[kBadReplies];
      return status;
    }
  }
  if (!connected_) {
    status.health = DriverHealth::kNotResponding;
    status.reason = "arm not connected";
  }
  return status;
}

CommandResult DynamixelArm::CheckCommandable() const {
  const DriverStatus status = Status();
  if (status.health == DriverHealth::kNotResponding) return CommandResult::kRejectedNotResponding;
  // A servo in hardware-error shutdown has cleared its Torque Enable.
  if (status.health == DriverHealth::kFault || !powered_) return CommandResult::kRejectedNotPowered;
  return CommandResult::kAccepted;
}

bool DynamixelArm::EnsureMode(Mode mode) {
  if (mode_ == mode) return true;
  const std::uint8_t value =
      mode == Mode::kPosition ? xseries::kPositionControlMode : xseries::kVelocityControlMode;
  const bool ok = WriteEach(xseries::kTorqueEnable, 0) &&
                  WriteEach(xseries::kOperatingMode, value) &&
                  WriteEach(xseries::kTorqueEnable, powered_ ? 1 : 0);
  mode_ = ok ? mode : Mode::kNone;
  return ok;
}

CommandResult DynamixelArm::SetPower(bool on) {
  const DriverStatus status = Status();
  if (status.health == DriverHealth::kNotResponding) return CommandResult::kRejectedNotResponding;
  if (on && status.health == DriverHealth::kFault) return CommandResult::kRejectedNotPowered;
  if (!WriteEach(xseries::kTorqueEnable, on ? 1 : 0)) return CommandResult::kRejectedNotResponding;
  powered_ = on;
  state_.powered = on && !joints_[0].fault && !joints_[1].fault;
  if (on && mode_ == Mode::kPosition) {
    // Hold where the arm is rather than jump to a stale goal.
    target_ = state_.angles;
    CommandJointPositions(target_);
  }
  return CommandResult::kAccepted;
}

CommandResult DynamixelArm::CommandJointVelocities(const JointVector& rates) {
  if (!rates.allFinite()) return CommandResult::kRejectedInvalid;
  if (const CommandResult check = CheckCommandable(); check != CommandResult::kAccepted) {
    return check;
  }
  if (!EnsureMode(Mode::kVelocity)) return CommandResult::kRejectedNotResponding;
  std::vector<SyncWriteItem> items;
  for (int j = 0; j < kArmJointCount; ++j) {
    const JointServoConfig& servo = config_.joints[j];
    commanded_rates_[j] = std::clamp(rates[j], -servo.max_velocity_rad_s, servo.max_velocity_rad_s);
    const std::int32_t units = VelocityUnits(servo.direction * commanded_rates_[j]);
    items.push_back({ids_[j], LittleEndian(static_cast<std::uint32_t>(units), 4)});
  }
  if (bus_.SyncWrite(xseries::kGoalVelocity.address, xseries::kGoalVelocity.size, items) !=
      ExchangeResult::kOk) {
    return CommandResult::kRejectedNotResponding;
  }
  return CommandResult::kAccepted;
}

CommandResult DynamixelArm::CommandJointPositions(const JointVector& angles) {
  if (!angles.allFinite()) return CommandResult::kRejectedInvalid;
  if (const CommandResult check = CheckCommandable(); check != CommandResult::kAccepted) {
    return check;
  }
  if (!EnsureMode(Mode::kPosition)) return CommandResult::kRejectedNotResponding;
  std::vector<SyncWriteItem> items;
  for (int j = 0; j < kArmJointCount; ++j) {
    const JointServoConfig& servo = config_.joints[j];
    target_[j] = std::clamp(angles[j], servo.min_angle_rad, servo.max_angle_rad);
    // Profile Velocity (112) then Goal Position (116): one 8-byte block.
    Bytes data = LittleEndian(
        static_cast<std::uint32_t>(std::max(VelocityUnits(servo.max_velocity_rad_s), 1)), 4);
    const Bytes goal = LittleEndian(static_cast<std::uint32_t>(AngleToPulse(j, target_[j])), 4);
    data.insert(data.end(), goal.begin(), goal.end());
    items.push_back({ids_[j], std::move(data)});
  }
  commanded_rates_ = JointVector::Zero();
  if (bus_.SyncWrite(xseries::kProfileVelocity.address, 8, items) != ExchangeResult::kOk) {
    return CommandResult::kRejectedNotResponding;
  }
  return CommandResult::kAccepted;
}

CommandResult DynamixelArm::Fold(ArmFoldPose pose) {
  return CommandJointPositions(FoldPoseAngles(pose));
}

JointVector DynamixelArm::FoldPoseAngles(ArmFoldPose pose) const {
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

}  // namespace sortie::hw::dynamixel
