#include "controllers/arm_controller.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace sortie::controllers {

namespace {

// R(a) (u, w) in the body x-z plane, positive a pointing down.
Eigen::Vector2d RotateInPlane(double a, const Eigen::Vector2d& uw) {
  const double c = std::cos(a), s = std::sin(a);
  return {uw.x() * c + uw.y() * s, -uw.x() * s + uw.y() * c};
}

// dR(a)/da (u, w).
Eigen::Vector2d RotateInPlaneDerivative(double a, const Eigen::Vector2d& uw) {
  const double c = std::cos(a), s = std::sin(a);
  return {-uw.x() * s + uw.y() * c, -uw.x() * c - uw.y() * s};
}

Eigen::Vector2d Link2(const ArmGeometry& geometry) {
  return {geometry.link2_length + geometry.effector_offset.x(), geometry.effector_offset.y()};
}

}  // namespace

Eigen::Vector2d ArmForwardKinematics(const ArmGeometry& geometry, const Eigen::Vector2d& q) {
  return geometry.shoulder_position + RotateInPlane(q.x(), {geometry.link1_length, 0.0}) +
         RotateInPlane(q.x() + q.y(), Link2(geometry));
}

Eigen::Matrix2d ArmJacobian(const ArmGeometry& geometry, const Eigen::Vector2d& q) {
  const Eigen::Vector2d d_link2 = RotateInPlaneDerivative(q.x() + q.y(), Link2(geometry));
  Eigen::Matrix2d jacobian;
  jacobian.col(0) = RotateInPlaneDerivative(q.x(), {geometry.link1_length, 0.0}) + d_link2;
  jacobian.col(1) = d_link2;
  return jacobian;
}

Eigen::Vector3d ArmEffectorInBody(const ArmGeometry& geometry, const Eigen::Vector2d& q) {
  const Eigen::Vector2d p = ArmForwardKinematics(geometry, q);
  return {p.x(), 0.0, p.y()};
}

std::optional<Eigen::Vector2d> ArmInverseKinematics(const ArmGeometry& geometry,
                                                    const Eigen::Vector2d& goal,
                                                    const Eigen::Vector2d& branch) {
  if (!goal.allFinite() || !branch.allFinite()) return std::nullopt;
  const Eigen::Vector2d link2 = Link2(geometry);
  const double l1 = geometry.link1_length;
  const double l2 = link2.norm();
  const Eigen::Vector2d d = goal - geometry.shoulder_position;
  const double cos_gamma = (d.squaredNorm() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (!(std::abs(cos_gamma) <= 1.0)) return std::nullopt;
  const double link2_angle = std::atan2(link2.y(), link2.x());
  // The branch: the sign of γ = ∠l − q_2 (wrapped) of the hint.
  const double hint_gamma = std::remainder(link2_angle - branch.y(), 2.0 * std::numbers::pi);
  const double gamma = std::copysign(std::acos(cos_gamma), hint_gamma == 0.0 ? 1.0 : hint_gamma);
  const double q1 = std::remainder(
      std::atan2(l2 * std::sin(gamma), l1 + l2 * std::cos(gamma)) - std::atan2(d.y(), d.x()),
      2.0 * std::numbers::pi);
  const double q2 = std::remainder(link2_angle - gamma, 2.0 * std::numbers::pi);
  return Eigen::Vector2d(q1, q2);
}

ArmController::ArmController(ArmControllerConfig config) : config_(config) {}

ArmCommand ArmController::Compute(const Eigen::Vector2d& joint_angles, const Eigen::Vector2d& goal,
                                  double dt) const {
  ArmCommand command;
  if (!joint_angles.allFinite() || !goal.allFinite()) {
    command.input_valid = false;
    return command;
  }
  const ArmGeometry& geometry = config_.geometry;
  const Eigen::Vector2d error = goal - ArmForwardKinematics(geometry, joint_angles);
  command.position_error = error.norm();
  command.converged = command.position_error <= config_.goal_tolerance;

  const double reach = Link2(geometry).norm();
  const double goal_distance = (goal - geometry.shoulder_position).norm();
  command.goal_reachable = goal_distance <= geometry.link1_length + reach &&
                           goal_distance >= std::abs(geometry.link1_length - reach);

  Eigen::Vector2d cartesian_velocity = config_.position_gain * error;
  const double speed = cartesian_velocity.norm();
  if (speed > config_.max_cartesian_speed) {
    cartesian_velocity *= config_.max_cartesian_speed / speed;
  }

  // Damped least squares with damping λ² = λ_max² (1 − (w / w_0)²) below the threshold w_0.
  const Eigen::Matrix2d jacobian = ArmJacobian(geometry, joint_angles);
  const double manipulability = std::abs(jacobian.determinant());
  double damping_squared = 0.0;
  if (manipulability < config_.singularity_threshold) {
    const double ratio = manipulability / config_.singularity_threshold;
    damping_squared = config_.max_damping * config_.max_damping * (1.0 - ratio * ratio);
  }
  const Eigen::Matrix2d regularised =
      jacobian * jacobian.transpose() + damping_squared * Eigen::Matrix2d::Identity();
  Eigen::Vector2d q_dot = jacobian.transpose() * regularised.inverse() * cartesian_velocity;
  if (!q_dot.allFinite()) q_dot.setZero();  // exactly singular and undamped: do not move

  const double fastest = q_dot.cwiseAbs().maxCoeff();
  if (fastest > config_.max_joint_speed) {
    q_dot *= config_.max_joint_speed / fastest;
    command.speed_limited = true;
  }
  if (dt > 0.0 && std::isfinite(dt)) {
    for (int i = 0; i < 2; ++i) {
      const double low = (geometry.min_joint_angles(i) - joint_angles(i)) / dt;
      const double high = (geometry.max_joint_angles(i) - joint_angles(i)) / dt;
      const double clamped = std::clamp(q_dot(i), std::min(low, 0.0), std::max(high, 0.0));
      if (clamped != q_dot(i)) command.at_joint_limit = true;
      q_dot(i) = clamped;
    }
  }
  command.joint_velocities = q_dot;
  return command;
}

}  // namespace sortie::controllers
