// The onboard camera as a marker detector (§6.6.1): frames at a fixed rate (30 Hz); a marker is
// detected when all four corners lie inside the field of view, its centre is within the range,
// its face is turned towards the camera (angle between the marker's z axis and the direction to
// the camera below max_view_angle), and the centre and corners are in line of sight (ray casts
// by the caller: the arm or a package can hide a marker). The detected pose is noisy, more so
// further away (the thesis notes the estimate "is dependent on the distance").
//
// Frames: camera optical frame (z forward, x right, y down), metres, radians. Noise: position
// σ = σ_0 + σ_2 d² per axis (d the distance, m); orientation exp([n]×), n ~ N(0, σ_r² I).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "hw/sim/random_stream.h"

namespace sortie::hw::sim {

struct CameraConfig {
  double rate_hz = 30.0;
  double horizontal_fov_rad = 1.2;
  double vertical_fov_rad = 0.9;
  double min_range_m = 0.1;
  double max_range_m = 4.0;
  double max_view_angle_rad = 1.2;
  double position_noise_m = 0.001;       // σ_0
  double position_noise_per_m2 = 0.004;  // σ_2, m per m²
  double orientation_noise_rad = 0.02;
};

struct MarkerInWorld {
  int id = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world, z out of the face
  double size_m = 0.06;
};

struct MarkerDetection {
  int id = 0;
  Eigen::Isometry3d pose_in_camera = Eigen::Isometry3d::Identity();
};

// line_of_sight(from, to): nothing blocks the segment (world frame).
using LineOfSightFunction = std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>;

class CameraModel {
 public:
  CameraModel(CameraConfig config, std::uint64_t seed);

  // True (once) when a frame is due at `time_s`: every 1/rate_hz from t = 0.
  bool FrameDue(double time_s);

  // Geometric visibility only (field of view, range, facing), no occlusion.
  bool InView(const Eigen::Isometry3d& camera_in_world, const MarkerInWorld& marker) const;

  // The markers detected in one frame, with noise, in ascending input order.
  std::vector<MarkerDetection> Observe(const Eigen::Isometry3d& camera_in_world,
                                       std::span<const MarkerInWorld> markers,
                                       const LineOfSightFunction& line_of_sight);

  const CameraConfig& config() const { return config_; }

 private:
  CameraConfig config_;
  RandomStream random_;
  std::uint64_t next_frame_index_ = 0;
};

}  // namespace sortie::hw::sim
