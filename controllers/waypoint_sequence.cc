#include "controllers/waypoint_sequence.h"

#include <algorithm>
#include <cmath>

namespace sortie::controllers {

WaypointSequence::WaypointSequence(const Eigen::Vector3d& start_position, double start_yaw,
                                   const std::vector<Waypoint>& waypoints,
                                   PolynomialReferenceConfig config)
    : start_position_(start_position), start_yaw_(start_yaw) {
  Eigen::Vector3d from = start_position;
  double from_yaw = start_yaw;
  double time = 0.0;
  segments_.reserve(waypoints.size());
  for (const Waypoint& waypoint : waypoints) {
    PolynomialReference polynomial =
        PolynomialReference::RestToRest(from, from_yaw, waypoint.position, waypoint.yaw, config);
    const double hold = std::isfinite(waypoint.hold_time) ? std::max(0.0, waypoint.hold_time) : 0.0;
    const double end = time + polynomial.Duration() + hold;
    segments_.push_back({time, end, std::move(polynomial)});
    time = end;
    from = waypoint.position;
    // Continue from the yaw the polynomial actually reached (unwrapped), so yaw stays continuous.
    from_yaw = segments_.back().polynomial.Evaluate(segments_.back().polynomial.Duration()).yaw;
  }
  duration_ = time;
}

int WaypointSequence::WaypointIndex(double t) const {
  if (segments_.empty()) return -1;
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                                   [](double time, const Segment& s) { return time < s.hold_end; });
  if (it == segments_.end()) return static_cast<int>(segments_.size()) - 1;
  return static_cast<int>(it - segments_.begin());
}

ReferencePoint WaypointSequence::Evaluate(double t) const {
  if (segments_.empty()) {
    ReferencePoint point;
    point.position = start_position_;
    point.yaw = start_yaw_;
    return point;
  }
  const Segment& segment = segments_[static_cast<std::size_t>(WaypointIndex(t))];
  return segment.polynomial.Evaluate(t - segment.start_time);
}

}  // namespace sortie::controllers
