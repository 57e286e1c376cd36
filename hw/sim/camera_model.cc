#include "hw/sim/camera_model.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace sortie::hw::sim {
namespace {

std::array<Eigen::Vector3d, 4> Corners(const MarkerInWorld& marker) {
  const double h = 0.5 * marker.size_m;
  return {marker.pose * Eigen::Vector3d(h, h, 0.0), marker.pose * Eigen::Vector3d(-h, h, 0.0),
          marker.pose * Eigen::Vector3d(-h, -h, 0.0), marker.pose * Eigen::Vector3d(h, -h, 0.0)};
}

}  // namespace

CameraModel::CameraModel(CameraConfig config, std::uint64_t seed)
    : config_(config), random_(seed, "camera") {}

bool CameraModel::FrameDue(double time_s) {
  const double period = 1.0 / config_.rate_hz;
  if (time_s + 1e-9 < static_cast<double>(next_frame_index_) * period) return false;
  while (static_cast<double>(next_frame_index_) * period <= time_s + 1e-9) ++next_frame_index_;
  return true;
}

bool CameraModel::InView(const Eigen::Isometry3d& camera_in_world,
                         const MarkerInWorld& marker) const {
  const Eigen::Isometry3d world_to_camera = camera_in_world.inverse();
  const Eigen::Vector3d centre = world_to_camera * marker.pose.translation();
  const double distance = centre.norm();
  if (distance < config_.min_range_m || distance > config_.max_range_m) return false;
  // Facing: the marker's z axis against the direction from the marker to the camera.
  const Eigen::Vector3d to_camera =
      (camera_in_world.translation() - marker.pose.translation()).normalized();
  const Eigen::Vector3d normal = marker.pose.linear().col(2);
  if (std::acos(std::clamp(normal.dot(to_camera), -1.0, 1.0)) > config_.max_view_angle_rad) {
    return false;
  }
  const double tan_h = std::tan(0.5 * config_.horizontal_fov_rad);
  const double tan_v = std::tan(0.5 * config_.vertical_fov_rad);
  for (const Eigen::Vector3d& corner_world : Corners(marker)) {
    const Eigen::Vector3d c = world_to_camera * corner_world;
    if (c.z() <= 0.0 || std::abs(c.x()) > tan_h * c.z() || std::abs(c.y()) > tan_v * c.z()) {
      return false;
    }
  }
  return true;
}

std::vector<MarkerDetection> CameraModel::Observe(const Eigen::Isometry3d& camera_in_world,
                                                  std::span<const MarkerInWorld> markers,
                                                  const LineOfSightFunction& line_of_sight) {
  std::vector<MarkerDetection> detections;
  const Eigen::Vector3d eye = camera_in_world.translation();
  for (const MarkerInWorld& marker : markers) {
    if (!InView(camera_in_world, marker)) continue;
    bool visible = line_of_sight(eye, marker.pose.translation());
    for (const Eigen::Vector3d& corner : Corners(marker)) {
      if (!visible) break;
      visible = line_of_sight(eye, corner);
    }
    if (!visible) continue;
    if (config_.pinhole.enabled) {
      if (std::optional<MarkerDetection> d = ObservePinhole(camera_in_world.inverse(), marker)) {
        detections.push_back(*d);
      }
      continue;
    }
    MarkerDetection detection;
    detection.id = marker.id;
    detection.pose_in_camera = camera_in_world.inverse() * marker.pose;
    const double distance = detection.pose_in_camera.translation().norm();
    const double sigma =
        config_.position_noise_m + config_.position_noise_per_m2 * distance * distance;
    Eigen::Vector3d rotation_noise;
    for (int i = 0; i < 3; ++i)
      detection.pose_in_camera.translation()[i] += random_.Normal(0.0, sigma);
    for (int i = 0; i < 3; ++i)
      rotation_noise[i] = random_.Normal(0.0, config_.orientation_noise_rad);
    const double angle = rotation_noise.norm();
    if (angle > 0.0) {
      detection.pose_in_camera.linear() =
          detection.pose_in_camera.linear() *
          Eigen::AngleAxisd(angle, rotation_noise / angle).toRotationMatrix();
    }
    detections.push_back(detection);
  }
  return detections;
}

PinholeIntrinsics CameraModel::Intrinsics() const {
  PinholeIntrinsics k;
  k.width = config_.pinhole.width_px;
  k.height = config_.pinhole.height_px;
  k.fx = k.fy = 0.5 * k.width / std::tan(0.5 * config_.horizontal_fov_rad);
  k.cx = 0.5 * k.width;
  k.cy = 0.5 * k.height;
  return k;
}

std::optional<MarkerDetection> CameraModel::ObservePinhole(const Eigen::Isometry3d& world_to_camera,
                                                           const MarkerInWorld& marker) {
  const PinholeIntrinsics k = Intrinsics();
  const std::array<Eigen::Vector3d, 4> corners = MarkerCorners(marker.size_m);
  std::array<Eigen::Vector2d, 4> pixels;
  bool inside = true;
  for (int i = 0; i < 4; ++i) {
    const std::optional<Eigen::Vector2d> uv = k.Project(world_to_camera * marker.pose * corners[i]);
    // Draw the noise whatever happens, so later frames see the same numbers.
    const Eigen::Vector2d noise(random_.Normal(0.0, config_.pinhole.pixel_noise_px),
                                random_.Normal(0.0, config_.pinhole.pixel_noise_px));
    if (!uv) {
      inside = false;
      continue;
    }
    pixels[i] = *uv + noise;
    if (pixels[i].x() < 0.0 || pixels[i].y() < 0.0 || pixels[i].x() > k.width ||
        pixels[i].y() > k.height) {
      inside = false;
    }
  }
  if (!inside) return std::nullopt;
  double perimeter = 0.0;
  for (int i = 0; i < 4; ++i) perimeter += (pixels[(i + 1) % 4] - pixels[i]).norm();
  if (perimeter < config_.pinhole.min_perimeter_rate * std::max(k.width, k.height)) {
    return std::nullopt;  // too small in the image to be detected
  }
  // A pose beyond twice the detection range, or whose corners reproject worse than 3 σ_px, is a
  // wrong solve, not a detection (planar_pnp.h).
  const PlanarPnpLimits limits =
      PlanarPnpLimits::ForCamera(config_.max_range_m, config_.pinhole.pixel_noise_px);
  const std::optional<PlanarPoseCandidates> solved =
      SolvePlanarPnpCandidates(pixels, marker.size_m, k);
  if (!solved || !limits.Admit(solved->candidates[0])) return std::nullopt;
  const PlanarPoseCandidate& best = solved->candidates[0];
  const PlanarPoseCandidate& other = solved->candidates[1];
  MarkerDetection detection{marker.id, best.pose, best.rms_error_px, std::nullopt};
  if (limits.Admit(other)) detection.mirror = MarkerPoseSolution{other.pose, other.rms_error_px};
  return detection;
}

}  // namespace sortie::hw::sim
