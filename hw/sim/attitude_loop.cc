#include "hw/sim/attitude_loop.h"

#include <algorithm>
#include <cmath>

#include "controllers/types.h"

namespace sortie::hw::sim {

AttitudeLoop::AttitudeLoop(AttitudeLoopConfig config) : config_(config) {}

void AttitudeLoop::Reset(double yaw) {
  commanded_yaw_ = yaw;
  integral_.setZero();
}

Eigen::Vector3d AttitudeLoop::Update(const Eigen::Vector3d& euler,
                                     const Eigen::Vector3d& euler_rates, double roll_command,
                                     double pitch_command, double yaw_rate_command, double dt) {
  const double roll_c = std::clamp(roll_command, -config_.max_tilt, config_.max_tilt);
  const double pitch_c = std::clamp(pitch_command, -config_.max_tilt, config_.max_tilt);
  const double yaw_rate_c =
      std::clamp(yaw_rate_command, -config_.max_yaw_rate, config_.max_yaw_rate);
  commanded_yaw_ = controllers::WrapAngle(commanded_yaw_ + yaw_rate_c * dt);  // ψ̇_c row of (4.1)

  const Eigen::Vector3d error(euler.x() - roll_c, euler.y() - pitch_c,
                              controllers::WrapAngle(euler.z() - commanded_yaw_));
  const Eigen::Vector3d rate_error = euler_rates - Eigen::Vector3d(0.0, 0.0, yaw_rate_c);
  integral_ =
      (integral_ + error * dt).cwiseMax(-config_.integral_limit).cwiseMin(config_.integral_limit);
  return -config_.stiffness.cwiseProduct(error) - config_.damping.cwiseProduct(rate_error) -
         config_.integral.cwiseProduct(integral_);  // (4.1)
}

Eigen::Vector3d AttitudeLoop::BodyTorque(const Eigen::Vector3d& inertia_diagonal,
                                         const Eigen::Vector3d& euler,
                                         const Eigen::Vector3d& euler_rates,
                                         const Eigen::Vector3d& euler_accelerations) {
  const double sr = std::sin(euler.x()), cr = std::cos(euler.x());
  const double sp = std::sin(euler.y()), cp = std::cos(euler.y());
  const double roll_rate = euler_rates.x(), pitch_rate = euler_rates.y(),
               yaw_rate = euler_rates.z();
  const Eigen::Vector3d omega = controllers::BodyRatesFromEulerRates(euler, euler_rates);
  // d/dt of W(φ, θ) ξ̇ at constant ξ̈ = 0: the velocity-dependent part of ω̇.
  const Eigen::Vector3d w_dot_xi_dot(-cp * pitch_rate * yaw_rate,
                                     -sr * roll_rate * pitch_rate + cr * cp * roll_rate * yaw_rate -
                                         sr * sp * pitch_rate * yaw_rate,
                                     -cr * roll_rate * pitch_rate - sr * cp * roll_rate * yaw_rate -
                                         cr * sp * pitch_rate * yaw_rate);
  const Eigen::Vector3d omega_dot =
      controllers::BodyRatesFromEulerRates(euler, euler_accelerations) + w_dot_xi_dot;
  const Eigen::Vector3d inertia_omega = inertia_diagonal.cwiseProduct(omega);
  return inertia_diagonal.cwiseProduct(omega_dot) + omega.cross(inertia_omega);
}

}  // namespace sortie::hw::sim
