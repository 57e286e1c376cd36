// The camera path over MAVLink (issue 18): marker detections as LANDING_TARGET (#149), the message
// a vision companion (a camera board running a fiducial detector) sends an autopilot for
// precision landing, which the autopilot or a router forwards to the offboard computer.
//
// One camera frame is one or more LANDING_TARGET messages with the frame's capture time in
// time_usec: one per marker detected (target_num = the marker id, position_valid = 1, x, y, z and
// q the marker's pose in MAV_FRAME_BODY_FRD, type VISION_FIDUCIAL, angle_x/angle_y/distance/size
// its offset from the image centre as the camera sees it), or, for a frame in which nothing was
// detected, one with position_valid = 0 (the camera is alive and sees nothing). Marker ids are
// 0..255 (target_num is a byte); a detection of a larger id is not sent.
//
// Frames: the pose is sent in the body frame (FRD), so sender and receiver need not agree on the
// camera's mounting: p_FRD = F p_FLU, R_FRD = F R_FLU with F = diag(1, -1, -1)
// (hw/mavlink/frames.h); the receiver maps it into its camera's optical frame with its own
// CameraInBody. Metres, radians; MAVLink quaternions (w, x, y, z).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "hw/mavlink/messages.h"
#include "hw/tracker.h"

namespace sortie::hw::mavlink {

// One detected marker of a frame as LANDING_TARGET; std::nullopt for an id above 255.
// `pose_in_camera` is in the optical frame of a camera mounted at `camera_in_body` (FLU body),
// `size_m` the marker's side (for size_x, size_y).
std::optional<LandingTarget> LandingTargetFromMarker(int id,
                                                     const Eigen::Isometry3d& pose_in_camera,
                                                     const Eigen::Isometry3d& camera_in_body,
                                                     double size_m, double capture_time_s);
// The message of a frame in which nothing was detected.
LandingTarget EmptyFrameLandingTarget(double capture_time_s);

// The marker's pose in the FLU body frame, std::nullopt when position_valid is not 1, the frame
// is not MAV_FRAME_BODY_FRD, or a value is not finite (a malformed message is dropped).
std::optional<Eigen::Isometry3d> MarkerInBodyFromLandingTarget(const LandingTarget& target);

struct LandingTargetTrackerConfig {
  Eigen::Isometry3d camera_in_body = Eigen::Isometry3d::Identity();  // FLU body
  double frame_timeout_s = 0.5;  // no LANDING_TARGET for this long: not responding
  double forget_after_s = 1.0;   // a marker not seen for this long drops out
};

// hw::Tracker over LANDING_TARGET messages, with the health semantics of the other trackers
// (hw::MarkerMemory, hw/tracker.h): healthy while frames arrive, a hidden marker ages and drops
// out after forget_after_s. Times are the receiver's clock (arrival), s:
// the vehicle's capture clock is not sortie's.
class LandingTargetTracker final : public Tracker {
 public:
  explicit LandingTargetTracker(LandingTargetTrackerConfig config);

  void OnLandingTarget(const LandingTarget& target, double receive_time_s);
  // Sets the time Output() and Status() are evaluated at.
  void SetTime(double now_s) { now_s_ = now_s; }

  TrackerOutput Output() const override;
  DriverStatus Status() const override;
  Eigen::Isometry3d CameraInBody() const override { return config_.camera_in_body; }

  std::uint64_t messages() const { return messages_; }
  std::uint64_t sightings() const { return sightings_; }
  std::uint64_t dropped() const { return dropped_; }  // valid-flagged but malformed

 private:
  LandingTargetTrackerConfig config_;
  MarkerMemory memory_;
  double now_s_ = 0.0;
  std::uint64_t messages_ = 0;
  std::uint64_t sightings_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace sortie::hw::mavlink
