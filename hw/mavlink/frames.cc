#include "hw/mavlink/frames.h"

#include <cmath>

#include "controllers/types.h"

namespace sortie::hw::mavlink {
namespace {
const Eigen::Matrix3d kFlip = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
}

Eigen::Matrix3d FrameConvention::WorldToNed() const {
  return Eigen::AngleAxisd(world_x_heading, Eigen::Vector3d::UnitZ()).toRotationMatrix() * kFlip;
}

Eigen::Vector3d FrameConvention::NedFromWorld(const Eigen::Vector3d& world) const {
  return WorldToNed() * world;
}

Eigen::Vector3d FrameConvention::WorldFromNed(const Eigen::Vector3d& ned) const {
  return WorldToNed().transpose() * ned;
}

Eigen::Vector3d FrameConvention::FrdFromFlu(const Eigen::Vector3d& flu) { return kFlip * flu; }
Eigen::Vector3d FrameConvention::FluFromFrd(const Eigen::Vector3d& frd) { return kFlip * frd; }

Eigen::Matrix3d FrameConvention::NedFrdFromWorldFlu(const Eigen::Matrix3d& world_flu) const {
  return WorldToNed() * world_flu * kFlip;
}

Eigen::Matrix3d FrameConvention::WorldFluFromNedFrd(const Eigen::Matrix3d& ned_frd) const {
  return WorldToNed().transpose() * ned_frd * kFlip;
}

Eigen::Vector3d FrameConvention::NedEulerFromWorld(const Eigen::Vector3d& world_euler) const {
  return {world_euler.x(), -world_euler.y(), NedYawFromWorld(world_euler.z())};
}

Eigen::Vector3d FrameConvention::WorldEulerFromNed(const Eigen::Vector3d& ned_euler) const {
  return {ned_euler.x(), -ned_euler.y(), WorldYawFromNed(ned_euler.z())};
}

double FrameConvention::NedYawFromWorld(double world_yaw) const {
  return controllers::WrapAngle(world_x_heading - world_yaw);
}

double FrameConvention::WorldYawFromNed(double ned_yaw) const {
  return controllers::WrapAngle(world_x_heading - ned_yaw);
}

Eigen::Matrix3d RotationFromMavlinkQuaternion(float w, float x, float y, float z) {
  Eigen::Quaterniond q(w, x, y, z);
  if (!(q.norm() > 1e-6) || !std::isfinite(q.norm())) return Eigen::Matrix3d::Identity();
  return q.normalized().toRotationMatrix();
}

Eigen::Vector4f MavlinkQuaternionFromRotation(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  return Eigen::Vector4f(static_cast<float>(q.w()), static_cast<float>(q.x()),
                         static_cast<float>(q.y()), static_cast<float>(q.z()));
}

}  // namespace sortie::hw::mavlink
