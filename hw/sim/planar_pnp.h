// Pose of a planar square marker from its four image corners (perspective-n-point for a plane):
// a DLT homography from the marker plane to normalised image coordinates, decomposed into
// R = [r1 r2 r1×r2] and t (Zhang 2000, "A flexible new technique for camera calibration", §3.1),
// R projected onto SO(3) by SVD, then Gauss-Newton on the pixel reprojection error over the six
// pose parameters. Our own solve with Eigen rather than OpenCV's calib3d: four points of a known
// square are all it needs (about 100 lines), and it keeps OpenCV out of the build; it is what
// ArUco's and Alvar's solvePnP calls do for one marker.
//
// Frames: the marker's corners at (±s/2, ±s/2, 0) in its own frame (z out of the face), the
// camera optical frame (z forward, x right, y down); pixels (u right, v down).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <optional>

namespace sortie::hw::sim {

struct PinholeIntrinsics {
  double fx = 1000.0, fy = 1000.0;  // px
  double cx = 640.0, cy = 512.0;    // px
  int width = 1280, height = 1024;  // px

  // u = fx x/z + cx, v = fy y/z + cy; nullopt behind the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_in_camera) const;
};

// The marker's corners in its own frame, in the order the projections must be given:
// (+h, +h), (−h, +h), (−h, −h), (+h, −h), h = size / 2.
std::array<Eigen::Vector3d, 4> MarkerCorners(double size_m);

// Marker pose in the camera frame from its four corner pixels; nullopt for a degenerate view
// (corners collinear, the solve not converging to a pose in front of the camera).
std::optional<Eigen::Isometry3d> SolvePlanarPnp(const std::array<Eigen::Vector2d, 4>& pixels,
                                                double size_m, const PinholeIntrinsics& intrinsics);

}  // namespace sortie::hw::sim
