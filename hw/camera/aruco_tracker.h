// The AR-marker tracker on a real camera (hw/tracker.h): frames from a FrameSource, markers from
// an ArucoDetector, with the health semantics of the simulated tracker (hw::MarkerMemory in
// hw/tracker.h, as hw/sim/ar_marker_tracker.h) so that missions behave alike:
// - the output is healthy while decodable frames arrive (the last within frame_timeout_s); a
//   camera that stops, or delivers empty frames, turns it unhealthy (Status kNotResponding);
// - a marker keeps its last pose and ages while it is hidden (occluded, out of view, or its pose
//   rejected), and drops out of the list after forget_after_s: the mission sees it blind, and
//   `tracking_lost` fires.
// Times are seconds on the caller's clock (the frame's capture time as the caller knows it).
#pragma once

#include <memory>

#include "hw/camera/aruco_detector.h"
#include "hw/camera/frame_source.h"
#include "hw/tracker.h"

namespace sortie::hw::camera {

struct ArucoTrackerConfig {
  double frame_timeout_s = 0.5;
  double forget_after_s = 1.0;
  // σ of a detected corner, px (sub-pixel refined corners of a sharp image: a few tenths): the
  // weight of the evidence that resolves an ambiguous pose over frames (hw/tracker.h). 0: each
  // frame's lower-error pose.
  double corner_noise_px = 0.5;
  Eigen::Isometry3d camera_in_body = Eigen::Isometry3d::Identity();
};

class ArucoTracker final : public Tracker {
 public:
  ArucoTracker(ArucoTrackerConfig config, ArucoDetector detector);

  // Detects markers in `frame` captured at `time_s` (an empty frame counts as no frame).
  void ProcessFrame(const cv::Mat& frame, double time_s);
  // Grabs one frame from `source` and processes it; false when the source had none.
  bool PollSource(FrameSource& source, double now_s);
  // Sets the time Output() and Status() are evaluated at.
  void SetTime(double now_s) { now_s_ = now_s; }

  TrackerOutput Output() const override;
  DriverStatus Status() const override;
  Eigen::Isometry3d CameraInBody() const override { return config_.camera_in_body; }

  const ArucoDetector& detector() const { return detector_; }

 private:
  ArucoTrackerConfig config_;
  ArucoDetector detector_;
  MarkerMemory memory_;
  double now_s_ = 0.0;
  cv::Mat frame_;
};

}  // namespace sortie::hw::camera
