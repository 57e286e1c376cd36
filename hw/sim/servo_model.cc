#include "hw/sim/servo_model.h"

#include <algorithm>
#include <cmath>

namespace sortie::hw::sim {

ServoModel::ServoModel(ServoModelConfig config) : config_(config) {}

void ServoModel::CommandVelocity(double rate) {
  mode_ = Mode::kVelocity;
  rate_ = std::clamp(rate, -config_.speed_limit, config_.speed_limit);
}

void ServoModel::CommandPosition(double angle) {
  mode_ = Mode::kPosition;
  target_ = std::clamp(angle, config_.min_angle, config_.max_angle);
}

double ServoModel::Rate(double angle) const {
  if (mode_ == Mode::kPosition) {
    return std::clamp(config_.position_gain * (target_ - angle), -config_.speed_limit,
                      config_.speed_limit);
  }
  if ((angle >= config_.max_angle && rate_ > 0.0) || (angle <= config_.min_angle && rate_ < 0.0)) {
    return 0.0;
  }
  return rate_;
}

bool ServoModel::AtTarget(double angle) const {
  return mode_ == Mode::kPosition && std::abs(target_ - angle) <= config_.position_tolerance;
}

}  // namespace sortie::hw::sim
