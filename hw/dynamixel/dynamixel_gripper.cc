#include "hw/dynamixel/dynamixel_gripper.h"

#include <cmath>

#include "hw/dynamixel/control_table.h"

namespace sortie::hw::dynamixel {

DynamixelGripper::DynamixelGripper(ServoBus* bus, GripperConfig config,
                                   int missed_polls_for_not_responding,
                                   MagnetCommand magnet_command, ContactReader contact_reader)
    : bus_(bus),
      config_(std::move(config)),
      missed_polls_for_not_responding_(missed_polls_for_not_responding),
      magnet_command_(std::move(magnet_command)),
      contact_reader_(std::move(contact_reader)) {
  static constexpr const char* kText[kCount] = {
      "not answering", "bad replies (timeouts or CRC errors)", "hardware error (shutdown)",
      "refused the setup writes", "no autopilot output connected"};
  const auto name = [&](Device& device, const char* role, std::uint8_t id, bool used) {
    device.id = id;
    device.used = used && bus_ != nullptr;
    for (int c = 0; c < kCount; ++c) {
      device.reasons[c] =
          std::string("gripper ") + role + " (ID " + std::to_string(id) + "): " + kText[c];
    }
  };
  name(magnet_servo_, "magnet servo", config_.servo_id, config_.magnet == MagnetOutput::kServo);
  name(contact_servo_, "contact switch servo", config_.contact_servo_id,
       config_.contact == ContactInput::kServoPort);
}

std::int32_t DynamixelGripper::WheelPulse(double angle_rad) const {
  return xseries::kCenterPulse +
         static_cast<std::int32_t>(std::lround(angle_rad / xseries::kRadiansPerPulse));
}

void DynamixelGripper::Account(Device& device, const Reply& reply) {
  if (reply.result == ExchangeResult::kTimeout || reply.result == ExchangeResult::kCrcMismatch ||
      reply.result == ExchangeResult::kWrongAnswer || reply.result == ExchangeResult::kPortError) {
    ++device.missed_polls;
    return;
  }
  device.missed_polls = 0;
  if (reply.alert && bus_ != nullptr) {
    const Reply error = bus_->Read(device.id, xseries::kHardwareErrorStatus.address,
                                   xseries::kHardwareErrorStatus.size);
    if (error.ok() && error.data[0] != 0 && !fault_) {
      // One servo may be both the magnet wheel and the switch's port: name it as the magnet.
      const bool is_magnet = magnet_servo_.used && magnet_servo_.id == device.id;
      fault_ = true;
      fault_reason_ = (is_magnet ? magnet_servo_ : device).reasons[kHardwareError];
    }
  }
}

DriverStatus DynamixelGripper::Connect(double now_s) {
  connected_ = false;
  fault_ = false;
  for (Device* device : {&magnet_servo_, &contact_servo_}) {
    if (!device->used) continue;
    const Reply ping = bus_->Ping(device->id);
    if (!ping.ok()) {
      device->missed_polls = missed_polls_for_not_responding_;
      return Status();
    }
    device->missed_polls = 0;
  }
  if (magnet_servo_.used) {
    for (const auto& [item, value] :
         {std::pair{xseries::kTorqueEnable, 0u},
          std::pair{xseries::kOperatingMode, std::uint32_t{xseries::kPositionControlMode}},
          std::pair{xseries::kTorqueEnable, 1u}}) {
      if (!bus_->Write(magnet_servo_.id, item.address, LittleEndian(value, item.size)).ok()) {
        fault_ = true;
        fault_reason_ = magnet_servo_.reasons[kRefusedSetup];
        return Status();
      }
    }
  }
  if (contact_servo_.used) {
    const std::uint16_t mode_address =
        static_cast<std::uint16_t>(xseries::kExternalPortMode1.address + config_.contact_port - 1);
    // External Port Mode is EEPROM: with the torque on the write is refused, so the torque is
    // turned off around it.
    // The port's servo may be the magnet wheel or an arm joint: its torque is restored.
    const Reply torque = bus_->Read(contact_servo_.id, xseries::kTorqueEnable.address, 1);
    bool ok = torque.ok();
    const bool was_on = ok && torque.data[0] != 0;
    if (was_on) {
      ok = bus_->Write(contact_servo_.id, xseries::kTorqueEnable.address, LittleEndian(0, 1)).ok();
    }
    ok = ok && bus_->Write(contact_servo_.id, mode_address,
                           LittleEndian(xseries::kExternalPortDigitalInputPullUp, 1))
                   .ok();
    if (was_on) {
      ok = ok &&
           bus_->Write(contact_servo_.id, xseries::kTorqueEnable.address, LittleEndian(1, 1)).ok();
    }
    if (!ok) {
      fault_ = true;
      fault_reason_ = contact_servo_.reasons[kRefusedSetup];
      return Status();
    }
  }
  connected_ = true;
  Release();
  Poll(now_s);
  return Status();
}

void DynamixelGripper::Poll(double now_s) {
  reading_.time_s = now_s;
  bool fresh = false;
  if (contact_servo_.used) {
    const std::uint16_t address = static_cast<std::uint16_t>(xseries::kExternalPortData1.address +
                                                             2 * (config_.contact_port - 1));
    const Reply reply = bus_->Read(contact_servo_.id, address, 2);
    Account(contact_servo_, reply);
    if (reply.ok()) {
      const bool level = FromLittleEndian(reply.data) != 0;
      reading_.contact = config_.contact_active_low ? !level : level;
      fresh = true;
    }
  } else if (config_.contact == ContactInput::kAutopilot && contact_reader_) {
    if (const std::optional<bool> contact = contact_reader_()) {
      reading_.contact = *contact;
      fresh = true;
    }
  } else if (config_.contact == ContactInput::kNone) {
    reading_.contact = false;
    fresh = true;
  }
  if (magnet_servo_.used && !(contact_servo_.used && contact_servo_.id == magnet_servo_.id)) {
    // The magnet servo is polled for its alert bit (its Hardware Error Status is read then).
    Account(magnet_servo_, bus_->Read(magnet_servo_.id, xseries::kTorqueEnable.address, 1));
  }
  if (fresh) last_update_s_ = now_s;
}

DriverStatus DynamixelGripper::Status() const {
  DriverStatus status;
  status.last_update_s = last_update_s_;
  if (fault_) {
    status.health = DriverHealth::kFault;
    status.reason = fault_reason_;
    return status;
  }
  if (config_.magnet != MagnetOutput::kServo && !magnet_command_) {
    status.health = DriverHealth::kFault;
    status.reason = magnet_servo_.reasons[kNoOutput];
    return status;
  }
  for (const Device* device : {&magnet_servo_, &contact_servo_}) {
    if (device->used && device->missed_polls >= missed_polls_for_not_responding_) {
      status.health = DriverHealth::kNotResponding;
      status.reason = device->reasons[kNotAnswering];
      return status;
    }
  }
  for (const Device* device : {&magnet_servo_, &contact_servo_}) {
    if (device->used && device->missed_polls > 0) {
      status.health = DriverHealth::kDegraded;
      status.reason = device->reasons[kBadReplies];
      return status;
    }
  }
  if (!connected_) {
    status.health = DriverHealth::kNotResponding;
    status.reason = "gripper not connected";
  }
  return status;
}

CommandResult DynamixelGripper::SetMagnet(bool engage) {
  if (config_.magnet != MagnetOutput::kServo) {
    if (!magnet_command_) return CommandResult::kRejectedNotResponding;
    const CommandResult result = magnet_command_(engage);
    if (result == CommandResult::kAccepted) reading_.engaged = engage;
    return result;
  }
  if (Status().health == DriverHealth::kNotResponding) return CommandResult::kRejectedNotResponding;
  if (fault_) return CommandResult::kRejectedNotPowered;
  const double angle = engage ? config_.engaged_angle_rad : config_.released_angle_rad;
  const Reply reply = bus_->Write(magnet_servo_.id, xseries::kGoalPosition.address,
                                  LittleEndian(static_cast<std::uint32_t>(WheelPulse(angle)), 4));
  Account(magnet_servo_, reply);
  // A refused goal (Data Limit Error: the angle is outside the servo's position limits).
  if (reply.result == ExchangeResult::kStatusError) return CommandResult::kRejectedInvalid;
  if (!reply.ok()) return CommandResult::kRejectedNotResponding;
  reading_.engaged = engage;
  return CommandResult::kAccepted;
}

}  // namespace sortie::hw::dynamixel
