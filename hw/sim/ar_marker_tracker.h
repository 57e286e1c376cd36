// The AR-marker tracker (Alvar in the thesis) over camera frames: it keeps each marker's last
// detected pose and reports it with its age; it is healthy while frames arrive (within
// frame_timeout_s), so a camera that stops responding makes the output invalid while a marker
// that is merely hidden only ages and, after forget_after_s, drops out of the list.
// Times in s on the caller's clock; poses in the camera optical frame (hw/tracker.h).
#pragma once

#include <vector>

#include "hw/driver_status.h"
#include "hw/sim/camera_model.h"
#include "hw/tracker.h"

namespace sortie::hw::sim {

using ArMarkerTrackerConfig = MarkerMemoryConfig;

class ArMarkerTracker {
 public:
  explicit ArMarkerTracker(ArMarkerTrackerConfig config = {});

  void OnFrame(double time_s, const std::vector<MarkerDetection>& detections);
  TrackerOutput Output(double now_s) const;
  DriverStatus Status(double now_s) const;

 private:
  MarkerMemory memory_;
};

}  // namespace sortie::hw::sim
