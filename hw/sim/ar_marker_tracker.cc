#include "hw/sim/ar_marker_tracker.h"

namespace sortie::hw::sim {

ArMarkerTracker::ArMarkerTracker(ArMarkerTrackerConfig config)
    : memory_(config, "no camera frames within timeout") {}

void ArMarkerTracker::OnFrame(double time_s, const std::vector<MarkerDetection>& detections) {
  memory_.OnFrame(time_s);
  for (const MarkerDetection& detection : detections) {
    memory_.Saw(detection.Sighting(), time_s);
  }
}

TrackerOutput ArMarkerTracker::Output(double now_s) const { return memory_.Output(now_s); }

DriverStatus ArMarkerTracker::Status(double now_s) const { return memory_.Status(now_s); }

}  // namespace sortie::hw::sim
