#include "controllers/visual_servoing.h"

#include <cmath>
#include <limits>

namespace sortie::controllers {

VisualServoing::VisualServoing(VisualServoingConfig config)
    : config_(config),
      marker_position_filter_(config.marker_filter_gain),
      last_marker_time_(-std::numeric_limits<double>::infinity()) {
  config_.goal_in_marker.orientation.normalize();
}

void VisualServoing::Start(const ReferencePoint& current) {
  start_ = current;
  marker_position_filter_.Reset();
  marker_initialized_ = false;
  goal_.reset();
  planned_goal_.reset();
  polynomial_.reset();
  plan_start_time_ = 0.0;
  last_marker_time_ = -std::numeric_limits<double>::infinity();
  replan_count_ = 0;
  refused_replans_ = 0;
}

VisualServoing::Goal VisualServoing::GoalFromMarker(const Pose& marker) const {
  const Eigen::Quaterniond body = marker.orientation * config_.goal_in_marker.orientation;
  const Eigen::Vector3d heading = body * Eigen::Vector3d::UnitX();
  Goal goal;
  goal.position = marker.position + marker.orientation * config_.goal_in_marker.position;
  goal.yaw = std::atan2(heading.y(), heading.x());
  return goal;
}

bool VisualServoing::UpdateMarker(double t, const Pose& marker_in_world) {
  const double q_norm = marker_in_world.orientation.norm();
  if (!std::isfinite(t) || !marker_in_world.position.allFinite() ||
      !marker_in_world.orientation.coeffs().allFinite() || !(q_norm > 1e-6) ||
      !((marker_in_world.position - Evaluate(t).position).norm() <= config_.max_marker_range)) {
    ++rejected_samples_;
    return false;
  }
  const Eigen::Quaterniond orientation = marker_in_world.orientation.normalized();
  marker_position_filter_.Update(marker_in_world.position);
  filtered_marker_.position = marker_position_filter_.value();
  filtered_marker_.orientation =
      marker_initialized_
          ? filtered_marker_.orientation.slerp(marker_position_filter_.gain(), orientation)
          : orientation;
  marker_initialized_ = true;
  last_marker_time_ = t;
  goal_ = GoalFromMarker(filtered_marker_);

  const bool replan =
      !planned_goal_ ||
      (goal_->position - planned_goal_->position).norm() > config_.replan_distance ||
      std::abs(WrapAngle(goal_->yaw - planned_goal_->yaw)) > config_.replan_yaw;
  return replan && Plan(t, *goal_);
}

bool VisualServoing::Plan(double t, const Goal& goal) {
  const ReferencePoint from = Evaluate(t);
  ReferencePoint to;
  to.position = goal.position;
  to.yaw = goal.yaw;
  const double duration = PolynomialReference::RestToRestDuration(
      (goal.position - from.position).norm(), WrapAngle(goal.yaw - from.yaw), config_.polynomial);
  // The boundary values of the moving start enter the solve scaled by T^n (n ≤ 4, snap): with
  // a long T they swamp the position in the solve's rounding. Refuse a polynomial that lost its
  // start rather than fly (and re-plan from) a jump.
  PolynomialReference polynomial(from, to, duration);
  const ReferencePoint start = polynomial.Evaluate(0.0);
  constexpr double kStartTolerance = 1e-3;  // m, rad
  if (!polynomial.coefficients().allFinite() ||
      !((start.position - from.position).norm() <= kStartTolerance) ||
      !(std::abs(start.yaw - from.yaw) <= kStartTolerance)) {
    ++refused_replans_;
    return false;
  }
  polynomial_.emplace(polynomial);
  plan_start_time_ = t;
  planned_goal_ = goal;
  ++replan_count_;
  return true;
}

ReferencePoint VisualServoing::Evaluate(double t) const {
  if (!polynomial_) return start_;
  return polynomial_->Evaluate(t - plan_start_time_);
}

double VisualServoing::Duration() const {
  if (!polynomial_) return std::numeric_limits<double>::infinity();
  return plan_start_time_ + polynomial_->Duration();
}

Eigen::Vector3d VisualServoing::goal_position() const {
  return goal_ ? goal_->position : start_.position;
}

double VisualServoing::goal_yaw() const { return goal_ ? goal_->yaw : start_.yaw; }

}  // namespace sortie::controllers
