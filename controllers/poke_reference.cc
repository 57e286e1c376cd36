#include "controllers/poke_reference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sortie::controllers {

PokeReference::PokeReference(const Eigen::Vector3d& standoff_position,
                             const Eigen::Vector3d& target_normal, double yaw,
                             PokeReferenceConfig config)
    : standoff_position_(standoff_position), yaw_(yaw), config_(config) {
  const double norm = target_normal.norm();
  valid_ = std::isfinite(norm) && norm > 1e-9 && std::isfinite(config_.period) &&
           config_.period > 0.0 && std::isfinite(config_.amplitude);
  if (valid_) normal_ = target_normal / norm;
}

double PokeReference::Duration() const {
  if (config_.cycles <= 0) return std::numeric_limits<double>::infinity();
  return config_.cycles * config_.period;
}

ReferencePoint PokeReference::Evaluate(double t) const {
  ReferencePoint point;
  point.position = standoff_position_;
  point.yaw = yaw_;
  if (!valid_) return point;
  const double time = std::clamp(t, 0.0, Duration());
  const double omega = 2.0 * std::numbers::pi / config_.period;
  const double s = std::sin(omega * time), c = std::cos(omega * time);
  const double a = config_.amplitude;
  point.position += normal_ * a * (1.0 - c);
  point.velocity = normal_ * a * omega * s;
  point.acceleration = normal_ * a * omega * omega * c;
  point.jerk = -normal_ * a * std::pow(omega, 3) * s;
  point.snap = -normal_ * a * std::pow(omega, 4) * c;
  if (t < 0.0 || t > Duration()) {  // at rest before the start and after the last cycle
    point.velocity.setZero();
    point.acceleration.setZero();
    point.jerk.setZero();
    point.snap.setZero();
  }
  return point;
}

}  // namespace sortie::controllers
