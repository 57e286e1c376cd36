#include "controllers/thrust_gain_estimator.h"

#include <algorithm>
#include <cmath>

#include "controllers/types.h"

namespace sortie::controllers {

ThrustGainEstimator::ThrustGainEstimator(ThrustGainEstimatorConfig config)
    : config_(config), filter_(config.mixing_gain) {
  config_.command_delay_steps = std::max(0, config_.command_delay_steps);
  Reset();
}

void ThrustGainEstimator::Reset() {
  filter_.Reset(
      std::clamp(config_.initial_thrust_gain, config_.min_thrust_gain, config_.max_thrust_gain));
  command_history_.clear();
  fast_mixing_time_left_ = 0.0;
}

void ThrustGainEstimator::SignalPayloadChange() {
  fast_mixing_time_left_ = config_.pickup_duration;
}

bool ThrustGainEstimator::Update(double dt, double thrust_command,
                                 const Eigen::Vector3d& euler_angles,
                                 const Eigen::Vector3d& body_acceleration) {
  if (std::isfinite(dt) && dt > 0.0) {
    fast_mixing_time_left_ = std::max(0.0, fast_mixing_time_left_ - dt);
  }
  command_history_.push_back(std::isfinite(thrust_command) ? thrust_command : 0.0);
  if (static_cast<int>(command_history_.size()) <= config_.command_delay_steps) return false;
  while (static_cast<int>(command_history_.size()) > config_.command_delay_steps + 1) {
    command_history_.pop_front();
  }
  const double u = command_history_.front();  // sent command_delay_steps updates ago
  if (!(u >= config_.min_thrust_command) || !euler_angles.allFinite() ||
      !body_acceleration.allFinite()) {
    return false;
  }
  const Eigen::Matrix3d rotation = RotationFromEuler(euler_angles);
  const double k_t = (body_acceleration - rotation.transpose() * kGravityVector).z() / u;  // (6.8)
  filter_.set_gain(fast_mixing_time_left_ > 0.0 ? config_.pickup_mixing_gain : config_.mixing_gain);
  filter_.Update(std::clamp(k_t, config_.min_thrust_gain, config_.max_thrust_gain));  // (6.9)
  filter_.Reset(std::clamp(filter_.value(), config_.min_thrust_gain, config_.max_thrust_gain));
  ++used_samples_;
  return true;
}

}  // namespace sortie::controllers
