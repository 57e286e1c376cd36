#include "controllers/acceleration_controller.h"

#include <algorithm>
#include <cmath>

namespace sortie::controllers {

namespace {
// The vertical component of the thrust vector never goes below this fraction of g, so a
// commanded free fall still gives a well-defined attitude.
constexpr double kMinimumVerticalThrustFraction = 0.1;
}  // namespace

AccelerationController::AccelerationController(AccelerationControllerConfig config)
    : config_(config), thrust_gain_(config.thrust_gain) {
  if (!(std::isfinite(thrust_gain_) && thrust_gain_ > 0.0)) thrust_gain_ = 0.2;
}

bool AccelerationController::set_thrust_gain(double thrust_gain) {
  if (!(std::isfinite(thrust_gain) && thrust_gain > 0.0)) return false;
  thrust_gain_ = thrust_gain;
  return true;
}

bool AccelerationController::set_attitude_bias(const Eigen::Vector2d& roll_pitch_bias) {
  if (!roll_pitch_bias.allFinite()) return false;
  attitude_bias_ = roll_pitch_bias;
  return true;
}

RpytCommand AccelerationController::HoverCommand() const {
  RpytCommand hover;
  hover.roll = attitude_bias_.x();
  hover.pitch = attitude_bias_.y();
  hover.yaw_rate = 0.0;
  hover.thrust = std::clamp(kGravity / thrust_gain_, config_.min_thrust, config_.max_thrust);
  return hover;
}

AccelerationControllerOutput AccelerationController::Compute(
    const QuadrotorState& state, const ReferencePoint& reference) const {
  AccelerationControllerOutput out;
  if (!AllFinite(state) || !AllFinite(reference)) {
    out.command = HoverCommand();
    out.input_valid = false;
    return out;
  }

  const Eigen::Vector3d position_gain(config_.position_gain_xy, config_.position_gain_xy,
                                      config_.position_gain_z);
  const Eigen::Vector3d velocity_gain(config_.velocity_gain_xy, config_.velocity_gain_xy,
                                      config_.velocity_gain_z);
  const Eigen::Vector3d e_p = reference.position - state.position;
  const Eigen::Vector3d e_v = reference.velocity - state.velocity;
  const Eigen::Vector3d feed_forward =
      reference.acceleration + config_.jerk_feedforward_time * reference.jerk;
  const Eigen::Vector3d a_d =
      position_gain.cwiseProduct(e_p) + velocity_gain.cwiseProduct(e_v) + feed_forward;  // (6.1)
  out.desired_acceleration = a_d;

  Eigen::Vector3d acceleration = a_d;
  const double norm = acceleration.norm();
  if (norm > config_.max_acceleration) {
    acceleration *= config_.max_acceleration / norm;
    out.saturation.acceleration = true;
  }

  // Thrust vector a_d − g: the body z axis must point along it.
  Eigen::Vector3d thrust_vector = acceleration - kGravityVector;
  const double minimum_vertical = kMinimumVerticalThrustFraction * kGravity;
  if (thrust_vector.z() < minimum_vertical) {
    thrust_vector.z() = minimum_vertical;
    out.saturation.acceleration = true;
  }
  const double horizontal = thrust_vector.head<2>().norm();
  const double max_horizontal = thrust_vector.z() * std::tan(config_.max_tilt);
  if (horizontal > max_horizontal) {
    thrust_vector.head<2>() *= max_horizontal / horizontal;
    out.saturation.tilt = true;
  }

  const double u_t = thrust_vector.norm();            // (6.3)
  const Eigen::Vector3d a_bar = thrust_vector / u_t;  // normalised, (6.3)
  const double psi = state.yaw();
  const double s_psi = std::sin(psi), c_psi = std::cos(psi);
  const double phi_d =
      std::asin(std::clamp(a_bar.x() * s_psi - a_bar.y() * c_psi, -1.0, 1.0));          // (6.4)
  const double theta_d = std::atan2(a_bar.x() * c_psi + a_bar.y() * s_psi, a_bar.z());  // (6.5)

  double thrust = u_t / thrust_gain_;
  if (thrust < config_.min_thrust || thrust > config_.max_thrust) {
    thrust = std::clamp(thrust, config_.min_thrust, config_.max_thrust);
    out.saturation.thrust = true;
  }

  double yaw_rate =
      config_.yaw_gain * WrapAngle(reference.yaw - psi) + reference.yaw_rate;  // (6.6)
  if (std::abs(yaw_rate) > config_.max_yaw_rate) {
    yaw_rate = std::clamp(yaw_rate, -config_.max_yaw_rate, config_.max_yaw_rate);
    out.saturation.yaw_rate = true;
  }

  out.command.roll = phi_d + attitude_bias_.x();  // (6.11)
  out.command.pitch = theta_d + attitude_bias_.y();
  out.command.yaw_rate = yaw_rate;
  out.command.thrust = thrust;
  out.commanded_acceleration =
      RotationFromEuler({phi_d, theta_d, psi}) * Eigen::Vector3d::UnitZ() * thrust * thrust_gain_ +
      kGravityVector;  // (6.2)
  return out;
}

}  // namespace sortie::controllers
