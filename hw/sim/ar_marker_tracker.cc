#include "hw/sim/ar_marker_tracker.h"

namespace sortie::hw::sim {

ArMarkerTracker::ArMarkerTracker(ArMarkerTrackerConfig config) : config_(config) {}

void ArMarkerTracker::OnFrame(double time_s, const std::vector<MarkerDetection>& detections) {
  last_frame_s_ = time_s;
  for (const MarkerDetection& detection : detections) {
    last_seen_[detection.id] = Seen{detection.pose_in_camera, time_s};
  }
}

TrackerOutput ArMarkerTracker::Output(double now_s) const {
  TrackerOutput output;
  output.time_s = now_s;
  output.healthy = now_s - last_frame_s_ <= config_.frame_timeout_s;
  for (const auto& [id, seen] : last_seen_) {
    const double age = now_s - seen.time_s;
    if (age <= config_.forget_after_s) output.markers.push_back({id, seen.pose_in_camera, age});
  }
  return output;
}

DriverStatus ArMarkerTracker::Status(double now_s) const {
  DriverStatus status;
  status.last_update_s = last_frame_s_;
  if (now_s - last_frame_s_ > config_.frame_timeout_s) {
    status.health = DriverHealth::kNotResponding;
    status.reason = "no camera frames within timeout";
  }
  return status;
}

}  // namespace sortie::hw::sim
