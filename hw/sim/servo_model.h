// A joint servo (Dynamixel in the thesis) in velocity or position mode: in position mode a
// proportional loop, rate = k (q_target − q), and in both modes the rate clamped to the speed
// limit (0.7 rad/s, DESIGN.md). Targets are clamped to the joint limits. Units: rad, rad/s, s.
#pragma once

namespace sortie::hw::sim {

struct ServoModelConfig {
  double speed_limit = 0.7;          // rad/s
  double position_gain = 5.0;        // 1/s
  double position_tolerance = 0.02;  // rad, "at target"
  double min_angle = -3.14159;       // rad
  double max_angle = 3.14159;        // rad
};

class ServoModel {
 public:
  enum class Mode { kVelocity, kPosition };

  explicit ServoModel(ServoModelConfig config = {});

  void CommandVelocity(double rate);
  void CommandPosition(double angle);
  // The rate command the servo applies at joint angle `angle`; velocity mode stops at the
  // joint limits.
  double Rate(double angle) const;
  bool AtTarget(double angle) const;

  Mode mode() const { return mode_; }
  double target() const { return target_; }
  const ServoModelConfig& config() const { return config_; }

 private:
  ServoModelConfig config_;
  Mode mode_ = Mode::kVelocity;
  double rate_ = 0.0;
  double target_ = 0.0;
};

}  // namespace sortie::hw::sim
