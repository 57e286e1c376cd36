// The 2-DOF arm (hw/arm.h) on two X-series DYNAMIXEL servos over a ServoBus.
//
// Control: joint positions and fold poses use Position Control Mode (Operating Mode 3): one
// SYNC_WRITE of Profile Velocity (112) + Goal Position (116), 8 contiguous bytes per servo, with
// the profile velocity at the joint's speed limit. Joint velocities use Velocity Control Mode
// (Operating Mode 1) and a SYNC_WRITE of Goal Velocity (104). Operating Mode is in EEPROM, so a
// change of mode turns the torque off, writes the mode and turns it on again (each a WRITE with
// its status packet): the joints are limp for those three exchanges (about 1 ms at 1 Mbaud).
// In velocity mode the servo ignores its position limits, so Poll() stops a joint that has
// reached a limit while moving outwards.
//
// Limits: Connect() writes each joint's Min/Max Position Limit (52/48) and Velocity Limit (44)
// from the configuration; commands are clamped to them as well.
//
// Health (Status()):
// - kNotResponding: a servo missed `missed_polls_for_not_responding` consecutive polls (no status
//   packet, or one with a wrong CRC). It returns to kOk when it answers again.
// - kDegraded: a servo missed fewer polls than that (one bad CRC, one timeout).
// - kFault: a servo set the alert bit and its Hardware Error Status (70) reads overload,
//   overheating, electrical shock, motor encoder or input voltage error. The servo has shut its
//   torque off; the fault is latched until the driver is reconnected (the servo needs a REBOOT).
// The reason names the joint, its ID and the condition ("shoulder servo (ID 1): overload"), and
// is stable text owned by the driver (valid while it lives).
//
// Threading: one thread (the control loop) calls every method. Times are the caller's clock.
#pragma once

#include <array>
#include <limits>
#include <string>

#include "hw/arm.h"
#include "hw/dynamixel/control_table.h"
#include "hw/dynamixel/dynamixel_config.h"
#include "hw/dynamixel/servo_bus.h"

namespace sortie::hw::dynamixel {

class DynamixelArm final : public Arm {
 public:
  DynamixelArm(ServoBus& bus, ArmConfig config);
  DynamixelArm(const DynamixelArm&) = delete;
  DynamixelArm& operator=(const DynamixelArm&) = delete;

  // Pings both servos (a ping without a valid answer up to kConnectPingAttempts times: a loaded
  // bus or a servo late at power-up), writes the limits and Position Control Mode with the torque
  // off, then powers the arm if `powered_at_start`. Returns the resulting status (kNotResponding
  // naming the first servo that did not answer, kFault for a wrong model or a refused write).
  static constexpr int kConnectPingAttempts = 3;
  DriverStatus Connect(double now_s);
  // One SYNC_READ of Present Velocity + Position from both servos, and of Hardware Error Status
  // from any servo whose status packet had the alert bit. Call once per control cycle.
  void Poll(double now_s);

  ArmJointState State() const override { return state_; }
  DriverStatus Status() const override;
  CommandResult SetPower(bool on) override;
  CommandResult CommandJointVelocities(const JointVector& rates) override;
  CommandResult CommandJointPositions(const JointVector& angles) override;
  CommandResult Fold(ArmFoldPose pose) override;
  JointVector FoldPoseAngles(ArmFoldPose pose) const override;

  // The last Hardware Error Status read from joint `joint` (0 shoulder, 1 elbow).
  std::uint8_t hardware_error(int joint) const { return joints_[joint].hardware_error; }

  // Conversions between joint angles/rates and the servo's units (pulses, 0.229 rev/min).
  std::int32_t AngleToPulse(int joint, double angle_rad) const;
  double PulseToAngle(int joint, std::int32_t pulse) const;

 private:
  enum class Mode { kNone, kPosition, kVelocity };
  enum Condition {
    kNotAnswering,
    kBadReplies,
    kOverload,
    kOverheating,
    kElectricalShock,
    kMotorEncoder,
    kInputVoltage,
    kWrongModel,
    kRefusedSetup,
    kConditionCount
  };
  struct JointRuntime {
    int missed_polls = 0;
    double last_update_s = -std::numeric_limits<double>::infinity();
    std::uint8_t hardware_error = 0;
    bool fault = false;
    Condition fault_condition = kOverload;
    std::array<std::string, kConditionCount> reasons;
  };

  bool EnsureMode(Mode mode);
  bool WriteEach(ControlItem item, std::uint32_t value);
  CommandResult CheckCommandable() const;
  void LatchHardwareError(int joint, std::uint8_t bits);

  ServoBus& bus_;
  ArmConfig config_;
  std::array<std::uint8_t, kArmJointCount> ids_;
  std::array<JointRuntime, kArmJointCount> joints_;
  Mode mode_ = Mode::kNone;
  bool connected_ = false;
  bool powered_ = false;
  JointVector target_ = JointVector::Zero();
  JointVector commanded_rates_ = JointVector::Zero();
  ArmJointState state_;
};

}  // namespace sortie::hw::dynamixel
