#include "hw/tracker.h"

namespace sortie::hw {

MarkerMemory::MarkerMemory(MarkerMemoryConfig config, std::string_view no_frames_reason)
    : config_(config), no_frames_reason_(no_frames_reason) {}

void MarkerMemory::Saw(int id, const Eigen::Isometry3d& pose_in_camera, double time_s) {
  last_seen_[id] = Seen{pose_in_camera, time_s};
}

TrackerOutput MarkerMemory::Output(double now_s) const {
  TrackerOutput output;
  output.time_s = now_s;
  output.healthy = now_s - last_frame_s_ <= config_.frame_timeout_s;
  for (const auto& [id, seen] : last_seen_) {
    const double age = now_s - seen.time_s;
    if (age <= config_.forget_after_s) output.markers.push_back({id, seen.pose_in_camera, age});
  }
  return output;
}

DriverStatus MarkerMemory::Status(double now_s) const {
  DriverStatus status;
  status.last_update_s = last_frame_s_;
  if (now_s - last_frame_s_ > config_.frame_timeout_s) {
    status.health = DriverHealth::kNotResponding;
    status.reason = no_frames_reason_;
  }
  return status;
}

}  // namespace sortie::hw
