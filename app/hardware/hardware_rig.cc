#include "app/hardware/hardware_rig.h"

#include <sstream>
#include <system_error>

namespace sortie::app {

namespace {
constexpr std::string_view kNotConfigured = "not configured in the hardware file";
hw::DriverStatus NotConfigured() {
  hw::DriverStatus status;
  status.health = hw::DriverHealth::kNotResponding;
  status.reason = kNotConfigured;
  return status;
}
}  // namespace

hw::DriverStatus AbsentArm::Status() const { return NotConfigured(); }
hw::DriverStatus AbsentGripper::Status() const { return NotConfigured(); }
hw::DriverStatus AbsentTracker::Status() const { return NotConfigured(); }

HardwareRig::HardwareRig(const HardwareConfig& config,
                         std::unique_ptr<hw::mavlink::MavlinkAutopilot> autopilot,
                         const hw::mavlink::Clock& clock)
    : autopilot_(std::move(autopilot)) {
  std::ostringstream description;
  description << "autopilot " << config.autopilot_driver;
  drivers_.autopilot = autopilot_.get();
  drivers_.arm = &absent_arm_;
  drivers_.gripper = &absent_gripper_;
  drivers_.tracker = &absent_tracker_;
  if (config.arm_gripper) {
    const hw::dynamixel::ArmGripperConfig& devices = *config.arm_gripper;
    const bool gripper_on_bus =
        config.has_gripper && (devices.gripper.magnet == hw::dynamixel::MagnetOutput::kServo ||
                               devices.gripper.contact == hw::dynamixel::ContactInput::kServoPort);
    if (config.has_arm || gripper_on_bus) {
      try {
        bus_ = std::make_unique<hw::dynamixel::ServoBus>(hw::dynamixel::ServoBusConfig{
            devices.arm.port, devices.arm.baud_rate, devices.arm.response_timeout});
      } catch (const std::system_error& error) {
        error_ = "servo bus " + devices.arm.port + ": " + error.what();
        return;
      }
    }
    const double now = clock.Now();
    if (config.has_arm) {
      arm_ = std::make_unique<hw::dynamixel::DynamixelArm>(*bus_, devices.arm);
      const hw::DriverStatus status = arm_->Connect(now);
      if (!status.usable()) {
        error_ = "arm on " + devices.arm.port + ": " + std::string(status.reason);
        return;
      }
      drivers_.arm = arm_.get();
      description << ", arm dynamixel " << devices.arm.port << " (IDs "
                  << int{devices.arm.joints[0].id} << ", " << int{devices.arm.joints[1].id} << ")";
    }
    if (config.has_gripper) {
      gripper_ = std::make_unique<hw::dynamixel::DynamixelGripper>(
          bus_.get(), devices.gripper, devices.arm.missed_polls_for_not_responding);
      const hw::DriverStatus status = gripper_->Connect(now);
      if (!status.usable()) {
        error_ = "gripper: " + std::string(status.reason);
        return;
      }
      drivers_.gripper = gripper_.get();
      description << ", gripper";
      if (devices.gripper.magnet == hw::dynamixel::MagnetOutput::kServo) {
        description << " servo " << int{devices.gripper.servo_id};
      }
    }
  }
  if (!config.has_arm) description << ", no arm";
  if (!config.has_gripper) description << ", no gripper";
  if (config.camera && config.camera->source == "mavlink") {
    camera_ =
        std::make_unique<hw::mavlink::LandingTargetTracker>(hw::mavlink::LandingTargetTrackerConfig{
            config.camera->camera_in_body, config.camera->frame_timeout_s,
            config.camera->forget_after_s});
    autopilot_->set_landing_target_handler(
        [camera = camera_.get()](const hw::mavlink::LandingTarget& target, double now) {
          camera->OnLandingTarget(target, now);
        });
    drivers_.tracker = camera_.get();
    description << ", camera mavlink LANDING_TARGET";
  } else if (config.has_camera) {
    description << ", camera "
                << (config.camera ? config.camera->source + " not flown" : "not read (no OpenCV)");
  } else {
    description << ", no camera";
  }
  description_ = description.str();
  // The offboard setpoint stream on its own schedule: the servo bus's blocking transactions
  // (and anything else slow in the trial's loop) run on the loop's thread and cannot delay it.
  autopilot_->StartSetpointSender();
  drivers_.poll = [this](double now) {
    if (arm_) arm_->Poll(now);
    if (gripper_) gripper_->Poll(now);
    if (camera_) camera_->SetTime(now);
  };
}

}  // namespace sortie::app
