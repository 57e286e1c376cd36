// sortie's frames against MAVLink's.
//
//   sortie world W: z up, x along a fixed horizontal direction (controllers/types.h).
//   MAVLink local frame: NED (x north, y east, z down).
//   sortie body B: FLU (x forward, y left, z up). MAVLink body: FRD (x forward, y right, z down).
//
// `world_x_heading` is the heading of W's +x axis, clockwise from north, rad (0: W is
// north-west-up; π/2: W is east-north-up). With A = R_z(heading) F, F = diag(1, -1, -1):
//   p_NED = A p_W,   v_FRD = F v_FLU,   R_NED←FRD = A R_W←FLU F.
// For ZYX Euler angles this is (φ, θ, ψ)_NED = (φ, -θ, heading - ψ): roll keeps its sign, a
// sortie pitch (positive = nose down, thrust tilted towards +x) is a negative MAVLink pitch, and
// yaw turns the other way round. Body rates: (p, q, r)_FRD = (p, -q, -r)_FLU.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sortie::hw::mavlink {

struct FrameConvention {
  double world_x_heading = 0.0;  // rad, clockwise from north

  Eigen::Matrix3d WorldToNed() const;  // A
  Eigen::Vector3d NedFromWorld(const Eigen::Vector3d& world) const;
  Eigen::Vector3d WorldFromNed(const Eigen::Vector3d& ned) const;
  // Body vectors (rates, accelerations).
  static Eigen::Vector3d FrdFromFlu(const Eigen::Vector3d& flu);
  static Eigen::Vector3d FluFromFrd(const Eigen::Vector3d& frd);
  // Attitudes as rotation matrices (body → local frame).
  Eigen::Matrix3d NedFrdFromWorldFlu(const Eigen::Matrix3d& world_flu) const;
  Eigen::Matrix3d WorldFluFromNedFrd(const Eigen::Matrix3d& ned_frd) const;
  // ZYX Euler angles (roll, pitch, yaw), yaw wrapped to (-π, π].
  Eigen::Vector3d NedEulerFromWorld(const Eigen::Vector3d& world_euler) const;
  Eigen::Vector3d WorldEulerFromNed(const Eigen::Vector3d& ned_euler) const;
  // Headings: MAVLink yaw from sortie yaw and back.
  double NedYawFromWorld(double world_yaw) const;
  double WorldYawFromNed(double ned_yaw) const;
};

// MAVLink quaternions are (w, x, y, z).
Eigen::Matrix3d RotationFromMavlinkQuaternion(float w, float x, float y, float z);
Eigen::Vector4f MavlinkQuaternionFromRotation(const Eigen::Matrix3d& rotation);

}  // namespace sortie::hw::mavlink
