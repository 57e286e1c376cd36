// Visual-servoing reference (thesis §6.6.1: approach an object or shelf slot seen by the onboard
// camera). The goal is a vehicle pose fixed relative to a tracked marker; the marker pose from the
// tracker is exponentially filtered (position: (6.9)-style mixing, orientation: slerp by the same
// gain), and the reference for the trajectory tracker is a degree-9 polynomial (§6.3.3) to the
// goal, re-planned from the current reference point (position through snap, so the reference
// stays smooth) whenever the filtered goal moves more than a threshold from the planned one.
//
// Frames: the marker pose is the marker frame M in the world frame W (metres, unit quaternion);
// goal_in_marker is the vehicle body frame B at the goal expressed in M. The goal yaw is the
// heading of the goal body x axis projected on the horizontal plane. Times are s since Start().
// Until the first valid marker sample the reference holds the start point. Non-finite or
// non-unit-normable samples are rejected and counted (a tracker glitch never reaches the
// controller); a lost marker keeps the last goal.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "controllers/exponential_filter.h"
#include "controllers/polynomial_reference.h"

namespace sortie::controllers {

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

struct VisualServoingConfig {
  Pose goal_in_marker;              // the vehicle's goal pose in the marker frame
  double marker_filter_gain = 0.2;  // λ per marker sample
  double replan_distance = 0.03;    // m, goal shift that triggers a re-plan
  double replan_yaw = 0.05;         // rad, goal yaw shift that triggers a re-plan
  PolynomialReferenceConfig polynomial;
};

class VisualServoing : public ReferenceTrajectory {
 public:
  explicit VisualServoing(VisualServoingConfig config = {});

  // Begins at the vehicle's current reference point (or its measured pose at rest).
  void Start(const ReferencePoint& current);

  // One tracker sample at time t. Returns true if the reference was (re-)planned.
  bool UpdateMarker(double t, const Pose& marker_in_world);

  ReferencePoint Evaluate(double t) const override;
  // End of the current polynomial; ∞ before the first marker sample (not finished).
  double Duration() const override;

  // The filtered goal in W (meaningful once has_goal()).
  bool has_goal() const { return goal_.has_value(); }
  const Pose& filtered_marker() const { return filtered_marker_; }
  Eigen::Vector3d goal_position() const;
  double goal_yaw() const;
  int replan_count() const { return replan_count_; }
  int rejected_samples() const { return rejected_samples_; }
  // Time of the last accepted marker sample, s since Start (−∞ before any).
  double last_marker_time() const { return last_marker_time_; }

 private:
  struct Goal {
    Eigen::Vector3d position;
    double yaw;
  };
  Goal GoalFromMarker(const Pose& marker) const;
  void Plan(double t, const Goal& goal);

  VisualServoingConfig config_;
  ReferencePoint start_;
  ExponentialFilter<Eigen::Vector3d> marker_position_filter_;
  Pose filtered_marker_;
  bool marker_initialized_ = false;
  std::optional<Goal> goal_;          // the latest filtered goal
  std::optional<Goal> planned_goal_;  // the goal the current polynomial ends at
  std::optional<PolynomialReference> polynomial_;
  double plan_start_time_ = 0.0;
  double last_marker_time_;
  int replan_count_ = 0;
  int rejected_samples_ = 0;
};

}  // namespace sortie::controllers
