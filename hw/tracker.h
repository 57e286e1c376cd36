// An object tracker (§6.2.2 "Trackers"): the AR-marker tracker over the onboard camera. Its
// output is a list of tracked marker IDs with their poses, plus a health flag on the validity of
// the output, which the state machine's guards read (tracking lost, marker visible).
//
// Frames: marker poses are in the camera's optical frame (z along the view direction, x right,
// y down; metres, radians), as the AR tracker measures them; CameraInBody() maps them to the body
// frame. Ages are seconds on the caller's clock.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "hw/driver_status.h"

namespace sortie::hw {

struct TrackedMarker {
  int id = 0;
  Eigen::Isometry3d pose_in_camera = Eigen::Isometry3d::Identity();  // marker frame, z out of it
  double age_s = 0.0;  // time since the marker was last seen
};

struct TrackerOutput {
  double time_s = 0.0;
  // Valid output: the camera delivers frames. A marker not seen for a while is dropped from
  // `markers`; healthy with an empty list means "nothing in view".
  bool healthy = false;
  std::vector<TrackedMarker> markers;  // ascending id

  // The marker with `id`, nullptr when absent.
  const TrackedMarker* Find(int id) const {
    for (const TrackedMarker& marker : markers) {
      if (marker.id == id) return &marker;
    }
    return nullptr;
  }
};

class Tracker {
 public:
  virtual ~Tracker() = default;

  virtual TrackerOutput Output() const = 0;
  virtual DriverStatus Status() const = 0;
  virtual Eigen::Isometry3d CameraInBody() const = 0;
};

}  // namespace sortie::hw
