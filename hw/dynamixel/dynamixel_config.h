// Configuration of the DYNAMIXEL arm and the gripper: the [arm] and [gripper] tables of the
// hardware file (robot.toml, the same file as the autopilot's). The keys, their units and
// defaults are listed in docs/hardware_arm_camera.md. Parsing opens no device and reports every
// problem with its line, so that `sortie check --hardware robot.toml` can list them all.
#pragma once

#include <toml++/toml.h>
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hw/arm.h"

namespace sortie::hw::dynamixel {

// One problem in a hardware file: 1-based line and column (0 when the key is missing).
struct ConfigProblem {
  int line = 0;
  int column = 0;
  std::string message;  // names the key: "arm.shoulder.id: expected an integer in 0..252, ..."
};

// One joint servo (an X-series servo in Position/Velocity Control Mode).
struct JointServoConfig {
  std::uint8_t id = 1;
  // Joint angle = direction * (present position - zero_pulse) * 2 pi / 4096 (hw/arm.h's angle
  // convention: (0, 0) stretched forward, positive lowers the arm).
  std::int32_t zero_pulse = 2048;
  int direction = 1;  // +1 or -1
  double min_angle_rad = -1.6;
  double max_angle_rad = 1.6;
  double max_velocity_rad_s = 0.7;  // written to Velocity Limit (44); commands are clamped to it
};

struct ArmConfig {
  std::string port = "/dev/ttyUSB0";
  unsigned baud_rate = 57600;
  std::chrono::milliseconds response_timeout{20};
  // Consecutive polls without an answer before a servo is "not responding".
  int missed_polls_for_not_responding = 3;
  double position_tolerance_rad = 0.02;  // at_target
  bool powered_at_start = true;
  std::array<JointServoConfig, kArmJointCount> joints = {
      JointServoConfig{1, 2048, 1, -1.6, 1.6, 0.7}, JointServoConfig{2, 2048, 1, -2.6, 2.6, 0.7}};
  // Fold poses (shoulder, elbow), rad, as hw/sim/sim_arm.h.
  JointVector folded{-0.6, -0.97};
  JointVector folded_right{1.2, -1.2};
  JointVector extended{0.5, -0.5};
};

// How the magnet wheel is turned.
enum class MagnetOutput {
  kServo,           // a servo on the arm's bus, turned to the engaged / released angle
  kAutopilotServo,  // an autopilot output by MAVLink DO_SET_SERVO (channel, PWM)
  kAutopilotRelay,  // an autopilot relay by MAVLink DO_SET_RELAY
};
// Where the contact switch is read.
enum class ContactInput {
  kServoPort,  // an XM540 external port of a servo on the bus, as a digital input with pull-up
  kAutopilot,  // read through the autopilot (provided by the MAVLink driver)
  kNone,       // no switch: contact is never reported
};

struct GripperConfig {
  MagnetOutput magnet = MagnetOutput::kServo;
  std::uint8_t servo_id = 3;           // kServo
  double engaged_angle_rad = 0.0;      // kServo: wheel angle that attracts
  double released_angle_rad = 1.5708;  // kServo: wheel angle that repels
  int autopilot_servo_channel = 9;     // kAutopilotServo
  int engaged_pwm_us = 1900;           // kAutopilotServo
  int released_pwm_us = 1100;          // kAutopilotServo
  int autopilot_relay = 0;             // kAutopilotRelay (engaged = relay on)
  ContactInput contact = ContactInput::kServoPort;
  std::uint8_t contact_servo_id = 3;  // kServoPort
  int contact_port = 1;               // kServoPort: external port 1..3
  bool contact_active_low = true;     // kServoPort: the switch pulls the input to ground
};

struct ArmGripperConfig {
  ArmConfig arm;
  GripperConfig gripper;
};

// Reads [arm] and [gripper] from a parsed hardware file (absent tables keep the defaults), adding
// one problem per bad key to `problems`; unknown keys are problems too.
ArmGripperConfig ParseArmGripperConfig(const toml::table& root,
                                       std::vector<ConfigProblem>& problems);
// Parses `text` (a whole hardware file; a TOML syntax error is one problem with its line).
ArmGripperConfig ParseArmGripperConfig(std::string_view text, std::vector<ConfigProblem>& problems);

}  // namespace sortie::hw::dynamixel
