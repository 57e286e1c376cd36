#include "hw/mavlink/marker_targets.h"

#include <algorithm>
#include <cmath>

#include "hw/mavlink/frames.h"
#include "hw/mavlink/protocol.h"

namespace sortie::hw::mavlink {
namespace {

const Eigen::Matrix3d kFlip = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // F, FLU <-> FRD

std::uint64_t Microseconds(double seconds) {
  return static_cast<std::uint64_t>(std::llround(std::max(0.0, seconds) * 1e6));
}

}  // namespace

std::optional<LandingTarget> LandingTargetFromMarker(int id,
                                                     const Eigen::Isometry3d& pose_in_camera,
                                                     const Eigen::Isometry3d& camera_in_body,
                                                     double size_m, double capture_time_s) {
  if (id < 0 || id > 255) return std::nullopt;
  const Eigen::Isometry3d in_body = camera_in_body * pose_in_camera;
  const Eigen::Vector3d p = kFlip * in_body.translation();
  const Eigen::Matrix3d r = kFlip * in_body.linear();
  const Eigen::Vector3d c = pose_in_camera.translation();  // optical: z along the view
  LandingTarget target;
  target.time_usec = Microseconds(capture_time_s);
  target.target_num = static_cast<std::uint8_t>(id);
  target.frame = kFrameBodyFrd;
  target.angle_x = static_cast<float>(std::atan2(c.x(), c.z()));
  target.angle_y = static_cast<float>(std::atan2(c.y(), c.z()));
  target.distance = static_cast<float>(c.norm());
  const float size =
      c.norm() > 0.0 ? static_cast<float>(2.0 * std::atan2(0.5 * size_m, c.norm())) : 0.0f;
  target.size_x = target.size_y = size;
  target.x = static_cast<float>(p.x());
  target.y = static_cast<float>(p.y());
  target.z = static_cast<float>(p.z());
  const Eigen::Vector4f q = MavlinkQuaternionFromRotation(r);
  target.q = {q[0], q[1], q[2], q[3]};
  target.type = kLandingTargetVisionFiducial;
  target.position_valid = 1;
  return target;
}

LandingTarget EmptyFrameLandingTarget(double capture_time_s) {
  LandingTarget target;
  target.time_usec = Microseconds(capture_time_s);
  target.frame = kFrameBodyFrd;
  target.type = kLandingTargetVisionFiducial;
  target.position_valid = 0;
  return target;
}

std::optional<Eigen::Isometry3d> MarkerInBodyFromLandingTarget(const LandingTarget& target) {
  if (target.position_valid != 1 || target.frame != kFrameBodyFrd) return std::nullopt;
  const Eigen::Vector3d p(target.x, target.y, target.z);
  const Eigen::Vector4d q(target.q[0], target.q[1], target.q[2], target.q[3]);
  if (!p.allFinite() || !q.allFinite() || std::abs(q.norm() - 1.0) > 1e-3) return std::nullopt;
  Eigen::Isometry3d in_body = Eigen::Isometry3d::Identity();
  in_body.linear() =
      kFlip * RotationFromMavlinkQuaternion(target.q[0], target.q[1], target.q[2], target.q[3]);
  in_body.translation() = kFlip * p;
  return in_body;
}

LandingTargetTracker::LandingTargetTracker(LandingTargetTrackerConfig config)
    : config_(config),
      memory_({.frame_timeout_s = config.frame_timeout_s, .forget_after_s = config.forget_after_s},
              "no LANDING_TARGET (camera frames) within timeout") {}

void LandingTargetTracker::OnLandingTarget(const LandingTarget& target, double receive_time_s) {
  ++messages_;
  now_s_ = std::max(now_s_, receive_time_s);
  memory_.OnFrame(receive_time_s);
  if (target.position_valid == 0) return;  // a frame with nothing in it
  const auto in_body = MarkerInBodyFromLandingTarget(target);
  if (!in_body) {
    ++dropped_;
    return;
  }
  ++sightings_;
  memory_.Saw(target.target_num, config_.camera_in_body.inverse() * *in_body, receive_time_s);
}

TrackerOutput LandingTargetTracker::Output() const { return memory_.Output(now_s_); }

DriverStatus LandingTargetTracker::Status() const { return memory_.Status(now_s_); }

}  // namespace sortie::hw::mavlink
