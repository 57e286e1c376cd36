#include "world/aerodynamics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sortie::world {

double GroundEffectGain(double height, const GroundEffectConfig& config) {
  if (!config.enabled || !(height > 0.0)) return 1.0;
  const double z = std::max(height, config.z_min_over_r * config.rotor_radius_m);
  const double ratio = config.rotor_radius_m / (4.0 * z);
  return 1.0 / (1.0 - ratio * ratio);  // Cheeseman-Bennett
}

Eigen::Vector3d RotorDragForce(double thrust, const Eigen::Vector3d& v_air,
                               const Eigen::Vector3d& body_z, const RotorDragConfig& config) {
  if (!config.enabled) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d in_plane = v_air - v_air.dot(body_z) * body_z;
  return -config.coefficient_s_per_m * std::max(0.0, thrust) * in_plane;
}

Eigen::Vector3d BodyDragForce(const Eigen::Vector3d& v_air, const Eigen::Matrix3d& rotation,
                              const BodyDragConfig& config) {
  if (!config.enabled) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d v_body = rotation.transpose() * v_air;
  const Eigen::Vector3d drag_body =
      -0.5 * kAirDensity * config.cd_area_m2.cwiseProduct(v_body.cwiseAbs().cwiseProduct(v_body));
  return rotation * drag_body;
}

double InducedVelocity(double thrust, const DownwashConfig& config) {
  const double disk_area =
      config.rotor_count * std::numbers::pi * config.rotor_radius_m * config.rotor_radius_m;
  return std::sqrt(std::max(0.0, thrust) / (2.0 * kAirDensity * disk_area));
}

double DownwashSpeed(const Eigen::Vector3d& point, const Eigen::Vector3d& rotor_centre,
                     const Eigen::Vector3d& jet_direction, double thrust,
                     const DownwashConfig& config) {
  if (!config.enabled) return 0.0;
  const Eigen::Vector3d relative = point - rotor_centre;
  const double along = relative.dot(jet_direction);
  if (along <= 0.0) return 0.0;
  const double radial = (relative - along * jet_direction).norm();
  // All rotors as one disk of the same area: R_eq = √n R.
  const double equivalent_radius =
      std::sqrt(static_cast<double>(config.rotor_count)) * config.rotor_radius_m;
  const double fully_contracted = 2.0 * InducedVelocity(thrust, config);  // far-wake momentum
  const double centreline = along <= config.core_length_m
                                ? fully_contracted
                                : fully_contracted * config.core_length_m / along;
  const double half_width = equivalent_radius + config.spread * along;
  return centreline * std::exp(-(radial * radial) / (half_width * half_width));
}

Eigen::Vector3d DownwashForce(double speed, const Eigen::Vector3d& jet_direction,
                              const Eigen::Vector3d& size, const Eigen::Matrix3d& box_rotation,
                              const DownwashConfig& config) {
  if (!config.enabled || speed <= 0.0) return Eigen::Vector3d::Zero();
  // Projected area of a box across the jet: Σ over axis pairs of face area times |cos|.
  const Eigen::Vector3d faces(size.y() * size.z(), size.x() * size.z(), size.x() * size.y());
  double area = 0.0;
  for (int i = 0; i < 3; ++i) area += faces[i] * std::abs(box_rotation.col(i).dot(jet_direction));
  return 0.5 * kAirDensity * config.drag_coefficient * area * speed * speed * jet_direction;
}

}  // namespace sortie::world
