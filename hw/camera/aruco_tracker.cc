#include "hw/camera/aruco_tracker.h"

#include <algorithm>
#include <utility>

namespace sortie::hw::camera {

ArucoTracker::ArucoTracker(ArucoTrackerConfig config, ArucoDetector detector)
    : config_(std::move(config)), detector_(std::move(detector)) {}

void ArucoTracker::ProcessFrame(const cv::Mat& frame, double time_s) {
  now_s_ = std::max(now_s_, time_s);
  if (frame.empty()) return;
  last_frame_s_ = time_s;
  for (const MarkerObservation& observation : detector_.Detect(frame)) {
    last_seen_[observation.id] = Seen{observation.pose_in_camera, time_s};
  }
}

bool ArucoTracker::PollSource(FrameSource& source, double now_s) {
  now_s_ = now_s;
  if (!source.Grab(frame_)) return false;
  ProcessFrame(frame_, now_s);
  return true;
}

TrackerOutput ArucoTracker::Output() const {
  TrackerOutput output;
  output.time_s = now_s_;
  output.healthy = now_s_ - last_frame_s_ <= config_.frame_timeout_s;
  for (const auto& [id, seen] : last_seen_) {
    const double age = now_s_ - seen.time_s;
    if (age <= config_.forget_after_s) output.markers.push_back({id, seen.pose_in_camera, age});
  }
  return output;
}

DriverStatus ArucoTracker::Status() const {
  DriverStatus status;
  status.last_update_s = last_frame_s_;
  if (now_s_ - last_frame_s_ > config_.frame_timeout_s) {
    status.health = DriverHealth::kNotResponding;
    status.reason = "no camera frames within timeout";
  }
  return status;
}

}  // namespace sortie::hw::camera
