// An object tracker (§6.2.2 "Trackers"): the AR-marker tracker over the onboard camera. Its
// output is a list of tracked marker IDs with their poses, plus a health flag on the validity of
// the output, which the state machine's guards read (tracking lost, marker visible).
//
// Frames: marker poses are in the camera's optical frame (z along the view direction, x right,
// y down; metres, radians), as the AR tracker measures them; CameraInBody() maps them to the body
// frame. Ages are seconds on the caller's clock.
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <map>
#include <string_view>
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

// The timeouts of a marker tracker's memory, s.
struct MarkerMemoryConfig {
  double frame_timeout_s = 0.5;  // no frame for longer: the output is invalid (kNotResponding)
  double forget_after_s = 1.0;   // a marker not seen for longer drops out of the list
};

// What every marker tracker remembers between frames (hw/sim/ar_marker_tracker.h,
// hw/camera/aruco_tracker.h, hw/mavlink/marker_targets.h), so that they share one health
// semantics: each marker's last pose with the time it was seen, and the time of the last frame.
// Output(now_s) is healthy while the last frame is at most frame_timeout_s old and lists the
// markers seen at most forget_after_s ago with their ages (ascending id); Status(now_s) is
// kNotResponding with `no_frames_reason` (static text) past frame_timeout_s. A hidden marker only
// ages. Times are seconds on the caller's clock.
class MarkerMemory {
 public:
  MarkerMemory(MarkerMemoryConfig config, std::string_view no_frames_reason);

  // A frame arrived at `time_s` (with or without markers in it).
  void OnFrame(double time_s) { last_frame_s_ = time_s; }
  // Marker `id` was seen at `pose_in_camera` (optical frame) at `time_s`.
  void Saw(int id, const Eigen::Isometry3d& pose_in_camera, double time_s);

  TrackerOutput Output(double now_s) const;
  DriverStatus Status(double now_s) const;

 private:
  struct Seen {
    Eigen::Isometry3d pose_in_camera;
    double time_s;
  };
  MarkerMemoryConfig config_;
  std::string_view no_frames_reason_;
  std::map<int, Seen> last_seen_;
  double last_frame_s_ = -std::numeric_limits<double>::infinity();
};

}  // namespace sortie::hw
