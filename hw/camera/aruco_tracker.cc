#include "hw/camera/aruco_tracker.h"

#include <algorithm>
#include <utility>

namespace sortie::hw::camera {

ArucoTracker::ArucoTracker(ArucoTrackerConfig config, ArucoDetector detector)
    : config_(std::move(config)),
      detector_(std::move(detector)),
      memory_({.frame_timeout_s = config_.frame_timeout_s,
               .forget_after_s = config_.forget_after_s,
               .corner_noise_px = config_.corner_noise_px},
              "no camera frames within timeout") {}

void ArucoTracker::ProcessFrame(const cv::Mat& frame, double time_s) {
  now_s_ = std::max(now_s_, time_s);
  if (frame.empty()) return;
  memory_.OnFrame(time_s);
  for (const MarkerObservation& observation : detector_.Detect(frame)) {
    memory_.Saw(observation.Sighting(), time_s);
  }
}

bool ArucoTracker::PollSource(FrameSource& source, double now_s) {
  now_s_ = now_s;
  if (!source.Grab(frame_)) return false;
  ProcessFrame(frame_, now_s);
  return true;
}

TrackerOutput ArucoTracker::Output() const { return memory_.Output(now_s_); }

DriverStatus ArucoTracker::Status() const { return memory_.Status(now_s_); }

}  // namespace sortie::hw::camera
