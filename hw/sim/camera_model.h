// The onboard camera as a marker detector (§6.6.1): frames at a fixed rate (30 Hz); a marker is
// detected when all four corners lie inside the field of view, its centre is within the range,
// its face is turned towards the camera (angle between the marker's z axis and the direction to
// the camera below max_view_angle), and the centre and corners are in line of sight (ray casts
// by the caller: the arm or a package can hide a marker). The detected pose is noisy, more so
// further away (the thesis notes the estimate "is dependent on the distance").
//
// Frames: camera optical frame (z forward, x right, y down), metres, radians. Noise: position
// σ = σ_0 + σ_2 d² per axis (d the distance, m); orientation exp([n]×), n ~ N(0, σ_r² I).
//
// Pinhole mode (`pinhole.enabled`, the plant's camera, world/plant.h): instead of the true pose
// plus noise, the four corners are projected through the intrinsics (f from the horizontal field
// of view and the image width, square pixels, principal point at the image centre), each pixel
// gets N(0, σ_px²) noise, the marker is detected only when all corners fall inside the image and
// its image perimeter is at least min_perimeter_rate × the larger image side, and its pose is
// solved from the noisy corners (planar_pnp.h: IPPE's two candidates; the lower-error one is the
// detection, not detected when it lies beyond 2 × max_range_m or reprojects worse than 3 σ_px;
// the other one goes with it as the mirror where it passes the same limits, as a real detector's
// pose solver reports both, e.g. OpenCV's solvePnPGeneric). The error then grows with distance
// and obliquity by itself, as the thesis notes ("dependent on the distance"), and the mirror pose
// wins a share of frames, as it does on a real camera.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "hw/sim/planar_pnp.h"
#include "hw/sim/random_stream.h"
#include "hw/tracker.h"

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
  struct Pinhole {
    bool enabled = false;
    int width_px = 1280;
    int height_px = 1024;
    double pixel_noise_px = 0.3;
    double min_perimeter_rate = 0.03;
  } pinhole;
};

struct MarkerInWorld {
  int id = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world, z out of the face
  double size_m = 0.06;
};

struct MarkerDetection {
  int id = 0;
  Eigen::Isometry3d pose_in_camera = Eigen::Isometry3d::Identity();
  // Pinhole mode: the RMS reprojection error of pose_in_camera, and IPPE's other candidate where
  // it passes the same limits (hw/tracker.h, MarkerSighting: the tracker resolves the ambiguity
  // over frames). Empty in the plain noise mode, whose pose is not ambiguous.
  double rms_error_px = 0.0;
  std::optional<MarkerPoseSolution> mirror;

  MarkerSighting Sighting() const { return {id, {pose_in_camera, rms_error_px}, mirror}; }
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
  // The pinhole model's intrinsics (pinhole mode).
  PinholeIntrinsics Intrinsics() const;

 private:
  std::optional<MarkerDetection> ObservePinhole(const Eigen::Isometry3d& world_to_camera,
                                                const MarkerInWorld& marker);

  CameraConfig config_;
  RandomStream random_;
  std::uint64_t next_frame_index_ = 0;
};

}  // namespace sortie::hw::sim
