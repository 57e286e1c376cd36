// A sequence of waypoints flown as chained rest-to-rest degree-9 polynomials (§6.3.3), with an
// optional hold at each waypoint. Time 0 is the start of the first segment. World frame, m, s,
// rad.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "controllers/polynomial_reference.h"

namespace sortie::controllers {

struct Waypoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m
  double yaw = 0.0;                                    // rad
  double hold_time = 0.0;                              // s at rest at the waypoint
};

class WaypointSequence : public ReferenceTrajectory {
 public:
  WaypointSequence(const Eigen::Vector3d& start_position, double start_yaw,
                   const std::vector<Waypoint>& waypoints, PolynomialReferenceConfig config = {});

  ReferencePoint Evaluate(double t) const override;
  double Duration() const override { return duration_; }

  // Index of the waypoint being approached or held at t (the last one after the end); -1 if
  // the sequence is empty.
  int WaypointIndex(double t) const;
  std::size_t size() const { return segments_.size(); }

 private:
  struct Segment {
    double start_time;  // s
    double hold_end;    // s, start_time + polynomial duration + hold
    PolynomialReference polynomial;
  };
  std::vector<Segment> segments_;
  Eigen::Vector3d start_position_;
  double start_yaw_;
  double duration_ = 0.0;
};

}  // namespace sortie::controllers
