// Pose of a planar square marker from its four image corners (perspective-n-point for a plane),
// our own solve with Eigen rather than OpenCV's calib3d (four points of a known square are all it
// needs, and it keeps OpenCV out of the simulated build):
//  1. the homography from the marker plane to normalised image coordinates, exact through the
//     four corners: an 8x8 linear solve (fixed-size LU, partial pivoting) on Hartley-normalised
//     points, with H(2,2) = 1 (not 0 while the marker centre is in front of the camera);
//  2. IPPE (Collins & Bartoli 2014, "Infinitesimal Plane-Based Pose Estimation", IJCV 109):
//     from the homography's value v and Jacobian J at the marker centre, the two rotations that
//     a plane seen through J allows in closed form (R = R_v [R22 ±c; ±bᵀ a], R_v turning the
//     optical axis onto the centre's ray), each with the translation that best fits the four
//     corners for that rotation (linear least squares in normalised coordinates);
//  3. each candidate refined by Gauss-Newton on the pixel reprojection error (analytic
//     Jacobian, six pose parameters, step halving; kRefineIterations below).
// A planar pose is ambiguous: the two candidates are the two local minima of the reprojection
// error (a mirror tilt of the marker about the viewing ray), nearly equal for a small, far or
// frontal marker. The old solver (a DLT homography, SVD, and Gauss-Newton from the homography's
// decomposition) fell into either, and now and then into a finite pose 10^9 m away.
//
// The rule (SolvePlanarPnp):
//  - a candidate with a corner behind the camera (z <= 1e-6 m) is no pose and is dropped;
//  - of the rest, the one with the lower RMS reprojection error is chosen;
//  - it is rejected ("not detected", nullopt) when its distance (marker centre to the optical
//    centre) lies outside [min_distance_m, max_distance_m] or its RMS error exceeds max_rms_px.
// PlanarPnpLimits::ForCamera gives the camera model's thresholds (camera_model.h): distance at
// most 2 × the detection range, RMS at most 3 σ_px + 1e-6 px. At the true minimum the sum of the
// eight squared residuals is σ² χ²(8 − 6 = 2), so RMS = σ √(χ²(2)/4) and P(RMS > 3σ) = e^-18 ≈
// 1.5·10^-8 per frame (≈10^-4 frames per 200 s trial at 30 Hz): a rejected frame is almost
// surely a wrong solve, not noise.
//
// Frames: the marker's corners at (±s/2, ±s/2, 0) in its own frame (z out of the face), the
// camera optical frame (z forward, x right, y down); pixels (u right, v down).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <limits>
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

// Gauss-Newton steps per IPPE candidate at most (step 3 above); a step is halved up to four
// times until it lowers the error, and the refinement stops when none does, the error fell by
// less than a part in 10^9, or the step is below 1e-10 (rad, m). IPPE's start is exact on
// noise-free corners. With 0.3 px noise on a 5 cm marker 3 plain steps left ~3 % of candidates
// more than 1e-6 from their minimum; and in a few % of such views the two candidates descend
// into one minimum (the valley between the mirror poses is flat and, with noise, can merge).
inline constexpr int kRefineIterations = 10;

struct PlanarPoseCandidate {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // marker in the camera frame
  double rms_error_px = 0.0;  // RMS over the four corners of |projected − given|
  bool in_front = false;      // every corner at z > 1e-6 m
};

// Both IPPE candidates of one view, refined; candidates[0] has the lower RMS error among those
// in front of the camera (a candidate behind the camera always sorts last).
struct PlanarPoseCandidates {
  std::array<PlanarPoseCandidate, 2> candidates;
};

// Both candidates; nullopt for degenerate input: a non-finite pixel or intrinsic, a non-positive
// size or focal length, corners whose homography is singular (three or four collinear, repeated
// corners), or no candidate in front of the camera.
std::optional<PlanarPoseCandidates> SolvePlanarPnpCandidates(
    const std::array<Eigen::Vector2d, 4>& pixels, double size_m,
    const PinholeIntrinsics& intrinsics);

// Plausibility limits of a solved pose (the rule above). The defaults accept any pose in front.
struct PlanarPnpLimits {
  double min_distance_m = 0.0;
  double max_distance_m = std::numeric_limits<double>::infinity();
  double max_rms_px = std::numeric_limits<double>::infinity();

  // The camera model's limits: distance in [0, 2 × detection_range_m], RMS ≤ 3 σ_px + 1e-6 px.
  static PlanarPnpLimits ForCamera(double detection_range_m, double pixel_noise_px);

  // In front of the camera, its distance within [min, max] and its RMS error at most max_rms_px.
  bool Admit(const PlanarPoseCandidate& candidate) const;
};

// The marker's pose in the camera frame (the chosen candidate), or nullopt when the input is
// degenerate or the chosen candidate breaks `limits`.
std::optional<Eigen::Isometry3d> SolvePlanarPnp(const std::array<Eigen::Vector2d, 4>& pixels,
                                                double size_m, const PinholeIntrinsics& intrinsics,
                                                const PlanarPnpLimits& limits = {});

}  // namespace sortie::hw::sim
