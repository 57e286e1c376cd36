// The magnetic gripper (hw/gripper.h) with its magnet wheel and contact switch on the servo bus,
// or on the autopilot through two seams.
//
// Magnet (GripperConfig::magnet):
// - kServo: an X-series servo on the bus in Position Control Mode; Grip() and Release() WRITE its
//   Goal Position (116) to the engaged / released wheel angle (with a status packet, so a refused
//   or unanswered command is reported).
// - kAutopilotServo / kAutopilotRelay: the `MagnetCommand` callback given at construction, which
//   the MAVLink driver provides (DO_SET_SERVO with the configured channel and PWM, or
//   DO_SET_RELAY). Without a callback those outputs reject every command (kRejectedNotResponding).
// Contact switch (GripperConfig::contact):
// - kServoPort: External Port Data n (152 + 2 (n - 1)) of an XM540 servo whose External Port Mode
//   n (56 + n - 1) Connect() sets to digital input with pull-up; the switch closes to ground when
//   `contact_active_low`.
// - kAutopilot: the `ContactReader` callback (nullopt: no reading this cycle).
// Health as DynamixelArm: a servo that misses polls is degraded then not responding; a hardware
// error (alert bit, then Hardware Error Status) of the magnet servo is a latched kFault naming it.
//
// One thread calls every method; times are the caller's clock.
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <optional>
#include <string>

#include "hw/dynamixel/dynamixel_config.h"
#include "hw/dynamixel/servo_bus.h"
#include "hw/gripper.h"

namespace sortie::hw::dynamixel {

// Engage (true) or release (false) the magnets through the autopilot.
using MagnetCommand = std::function<CommandResult(bool engage)>;
// The contact switch as the autopilot reads it; nullopt when no fresh reading.
using ContactReader = std::function<std::optional<bool>()>;

class DynamixelGripper final : public Gripper {
 public:
  // `bus` may be null when neither the magnet nor the switch is on the servo bus.
  DynamixelGripper(ServoBus* bus, GripperConfig config, int missed_polls_for_not_responding = 3,
                   MagnetCommand magnet_command = {}, ContactReader contact_reader = {});
  DynamixelGripper(const DynamixelGripper&) = delete;
  DynamixelGripper& operator=(const DynamixelGripper&) = delete;

  // Pings the bus devices, sets the magnet servo to Position Control Mode with its torque on and
  // the contact port to digital input; starts released.
  DriverStatus Connect(double now_s);
  // Reads the contact switch (and the magnet servo's Hardware Error Status after an alert).
  void Poll(double now_s);

  GripperReading State() const override { return reading_; }
  DriverStatus Status() const override;
  CommandResult Grip() override { return SetMagnet(true); }
  CommandResult Release() override { return SetMagnet(false); }

 private:
  enum Condition { kNotAnswering, kBadReplies, kHardwareError, kRefusedSetup, kNoOutput, kCount };
  struct Device {
    std::uint8_t id = 0;
    bool used = false;
    int missed_polls = 0;
    std::array<std::string, kCount> reasons;
  };

  CommandResult SetMagnet(bool engage);
  void Account(Device& device, const Reply& reply);
  std::int32_t WheelPulse(double angle_rad) const;

  ServoBus* bus_;
  GripperConfig config_;
  int missed_polls_for_not_responding_;
  MagnetCommand magnet_command_;
  ContactReader contact_reader_;
  Device magnet_servo_;
  Device contact_servo_;
  bool fault_ = false;
  std::string_view fault_reason_;
  bool connected_ = false;
  double last_update_s_ = -std::numeric_limits<double>::infinity();
  GripperReading reading_;
};

}  // namespace sortie::hw::dynamixel
