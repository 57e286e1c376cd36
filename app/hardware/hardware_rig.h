// The drivers of a hardware configuration, opened for a hardware trial (issues 18 and 19): the
// MAVLink autopilot (already connected by ConnectAutopilot), the DYNAMIXEL arm and gripper on
// their servo bus when robot.toml has [arm] / [gripper], and stand-ins that say "not fitted" for
// what the file does not configure (a mission that uses them sees a driver that is not
// responding, exactly as with a device that is unplugged).
#pragma once

#include <memory>
#include <string>

#include "app/hardware/hardware_config.h"
#include "app/hardware/hardware_trial.h"
#include "hw/dynamixel/dynamixel_arm.h"
#include "hw/dynamixel/dynamixel_gripper.h"
#include "hw/dynamixel/servo_bus.h"
#include "hw/mavlink/marker_targets.h"
#include "hw/mavlink/mavlink_autopilot.h"

namespace sortie::app {

// A device robot.toml does not configure: every reading stale, every command
// kRejectedNotResponding, Status() kNotResponding "not configured in the hardware file".
class AbsentArm final : public hw::Arm {
 public:
  hw::ArmJointState State() const override { return {}; }
  hw::DriverStatus Status() const override;
  hw::CommandResult SetPower(bool) override { return hw::CommandResult::kRejectedNotResponding; }
  hw::CommandResult CommandJointVelocities(const hw::JointVector&) override {
    return hw::CommandResult::kRejectedNotResponding;
  }
  hw::CommandResult CommandJointPositions(const hw::JointVector&) override {
    return hw::CommandResult::kRejectedNotResponding;
  }
  hw::CommandResult Fold(hw::ArmFoldPose) override {
    return hw::CommandResult::kRejectedNotResponding;
  }
  hw::JointVector FoldPoseAngles(hw::ArmFoldPose) const override { return hw::JointVector::Zero(); }
};
class AbsentGripper final : public hw::Gripper {
 public:
  hw::GripperReading State() const override { return {}; }
  hw::DriverStatus Status() const override;
  hw::CommandResult Grip() override { return hw::CommandResult::kRejectedNotResponding; }
  hw::CommandResult Release() override { return hw::CommandResult::kRejectedNotResponding; }
};
class AbsentTracker final : public hw::Tracker {
 public:
  hw::TrackerOutput Output() const override { return {}; }  // unhealthy, nothing tracked
  hw::DriverStatus Status() const override;
  Eigen::Isometry3d CameraInBody() const override { return Eigen::Isometry3d::Identity(); }
};

class HardwareRig {
 public:
  // Takes the connected autopilot; opens the servo bus and connects the arm and gripper when
  // configured; with [camera] source = "mavlink" the tracker is a LandingTargetTracker fed by the
  // autopilot's link (the vehicle's vision companion). On failure (a port that cannot be opened, a
  // servo that does not answer or is the wrong model) error() says which device and why, and
  // nothing was powered. Once open, the autopilot streams its setpoints from its own sender thread
  // (MavlinkAutopilot::StartSetpointSender), so `clock` must be safe to read from another thread
  // (the SteadyClock of `sortie run --hardware` is).
  HardwareRig(const HardwareConfig& config,
              std::unique_ptr<hw::mavlink::MavlinkAutopilot> autopilot,
              const hw::mavlink::Clock& clock);
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  // The drivers for RunHardwareTrial; poll reads the arm and the gripper.
  HardwareDrivers& drivers() { return drivers_; }
  hw::mavlink::MavlinkAutopilot& autopilot() { return *autopilot_; }
  // "autopilot mavlink:udp://..., arm dynamixel /dev/ttyUSB0 (IDs 1, 2), gripper servo 3, no
  // camera": what the trial flies with, for the user and the database.
  const std::string& description() const { return description_; }

 private:
  std::unique_ptr<hw::mavlink::MavlinkAutopilot> autopilot_;
  std::unique_ptr<hw::dynamixel::ServoBus> bus_;
  std::unique_ptr<hw::dynamixel::DynamixelArm> arm_;
  std::unique_ptr<hw::dynamixel::DynamixelGripper> gripper_;
  AbsentArm absent_arm_;
  AbsentGripper absent_gripper_;
  AbsentTracker absent_tracker_;
  std::unique_ptr<hw::mavlink::LandingTargetTracker> camera_;  // [camera] source = "mavlink"
  HardwareDrivers drivers_;
  std::string error_;
  std::string description_;
};

}  // namespace sortie::app
