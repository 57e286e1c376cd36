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
// Until the first valid marker sample the reference holds the start point. Rejected and counted
// (a tracker glitch never reaches the filter or the controller): non-finite or non-unit-normable
// samples, and samples farther than max_marker_range from the current reference point — no
// marker the onboard camera can detect is that far, so such a pose is a failed pose solve (the
// planar PnP of a small marker seen obliquely can converge to a pose 10^9 m away), not a
// sighting. A lost marker keeps the last goal.
//
// A re-plan starts from the current reference point with its velocity through snap (§6.3.3's
// polynomial with a moving start). Each re-plan inherits the previous polynomial's state, so a
// polynomial that did not start where it was asked to would corrupt every later one: a re-plan
// whose polynomial does not reproduce its start (position within 1 mm, all finite) is refused
// and counted, and the current plan kept.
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
  // m, a marker sample farther than this from the current reference point is rejected. A 0.08 m
  // marker at the detection limit of docs/plant.md's camera (perimeter ≥ 0.03 × 1280 px, 1.2 rad
  // horizontal field of view, f ≈ 940 px) is 7.8 m away; the thesis's workspace is a few metres.
  double max_marker_range = 10.0;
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
  // Re-plans refused because the polynomial lost its start point (see the header comment).
  int refused_replans() const { return refused_replans_; }
  // Time of the last accepted marker sample, s since Start (−∞ before any).
  double last_marker_time() const { return last_marker_time_; }

 private:
  struct Goal {
    Eigen::Vector3d position;
    double yaw;
  };
  Goal GoalFromMarker(const Pose& marker) const;
  // Returns false (plan unchanged) if the new polynomial does not start at the reference point.
  bool Plan(double t, const Goal& goal);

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
  int refused_replans_ = 0;
};

}  // namespace sortie::controllers
