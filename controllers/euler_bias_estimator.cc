#include "controllers/euler_bias_estimator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "controllers/types.h"

namespace sortie::controllers {

EulerBiasEstimator::EulerBiasEstimator(EulerBiasEstimatorConfig config)
    : config_(config), filter_(config.mixing_gain) {}

bool EulerBiasEstimator::AccelerationAngles(const Eigen::Vector3d& reported_euler,
                                            const Eigen::Vector3d& body_acceleration,
                                            Eigen::Vector2d* roll_pitch) const {
  if (!reported_euler.allFinite() || !body_acceleration.allFinite()) return false;
  const Eigen::Vector3d a_global =
      (Eigen::AngleAxisd(reported_euler.y(), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(reported_euler.x(), Eigen::Vector3d::UnitX())) *
      body_acceleration;  // (6.10)
  const Eigen::Vector3d thrust = a_global - kGravityVector;
  const double norm = thrust.norm();
  if (!(norm >= config_.min_thrust_fraction * kGravity)) return false;
  const Eigen::Vector3d a_bar = thrust / norm;
  roll_pitch->x() = std::asin(std::clamp(-a_bar.y(), -1.0, 1.0));  // (6.4), ψ = 0
  roll_pitch->y() = std::atan2(a_bar.x(), a_bar.z());              // (6.5), ψ = 0
  return true;
}

bool EulerBiasEstimator::Update(const Eigen::Vector3d& reported_euler,
                                const Eigen::Vector3d& body_acceleration) {
  Eigen::Vector2d acceleration_angles;
  if (!AccelerationAngles(reported_euler, body_acceleration, &acceleration_angles)) return false;
  const Eigen::Vector2d delta = reported_euler.head<2>() - acceleration_angles;  // (6.11)
  filter_.Update(delta.cwiseMax(-config_.max_bias).cwiseMin(config_.max_bias));
  return true;
}

Eigen::Vector2d EulerBiasEstimator::bias() const {
  return filter_.initialized() ? filter_.value() : Eigen::Vector2d::Zero();
}

}  // namespace sortie::controllers
