#include "hw/sim/planar_pnp.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <utility>

namespace sortie::hw::sim {

std::optional<Eigen::Vector2d> PinholeIntrinsics::Project(const Eigen::Vector3d& p) const {
  if (p.z() <= 1e-6) return std::nullopt;
  return Eigen::Vector2d(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy);
}

std::array<Eigen::Vector3d, 4> MarkerCorners(double size_m) {
  const double h = 0.5 * size_m;
  return {Eigen::Vector3d(h, h, 0.0), Eigen::Vector3d(-h, h, 0.0), Eigen::Vector3d(-h, -h, 0.0),
          Eigen::Vector3d(h, -h, 0.0)};
}

PlanarPnpLimits PlanarPnpLimits::ForCamera(double detection_range_m, double pixel_noise_px) {
  PlanarPnpLimits limits;
  limits.max_distance_m = 2.0 * detection_range_m;
  limits.max_rms_px = 3.0 * pixel_noise_px + 1e-6;
  return limits;
}

namespace {

constexpr double kMinDepth = 1e-6;  // m, as PinholeIntrinsics::Project

using Corners = std::array<Eigen::Vector3d, 4>;
using Pixels = std::array<Eigen::Vector2d, 4>;

// The homography from the marker plane (metres) to normalised image coordinates, exact through
// the four corners; nullopt when singular.
std::optional<Eigen::Matrix3d> Homography(const std::array<Eigen::Vector2d, 4>& image,
                                          double half_size) {
  // Hartley normalisation of the image points (centroid at 0, mean distance √2); the model is
  // the unit square (±1, ±1) and is scaled back by 1/half_size at the end.
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& q : image) centroid += 0.25 * q;
  double spread = 0.0;
  for (const Eigen::Vector2d& q : image) spread += 0.25 * (q - centroid).norm();
  if (!(spread > 0.0)) return std::nullopt;
  const double s = std::sqrt(2.0) / spread;
  static constexpr std::array<double, 4> kX = {1.0, -1.0, -1.0, 1.0};
  static constexpr std::array<double, 4> kY = {1.0, 1.0, -1.0, -1.0};
  // x (h20 X + h21 Y + 1) = h00 X + h01 Y + h02, likewise y; unknowns h00..h21 (h22 = 1).
  Eigen::Matrix<double, 8, 8> a;
  Eigen::Matrix<double, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d q = s * (image[i] - centroid);
    const double x = kX[i], y = kY[i];
    a.row(2 * i) << x, y, 1.0, 0.0, 0.0, 0.0, -q.x() * x, -q.x() * y;
    a.row(2 * i + 1) << 0.0, 0.0, 0.0, x, y, 1.0, -q.y() * x, -q.y() * y;
    b.segment<2>(2 * i) = q;
  }
  // Partial pivoting: a singular system gives a non-finite or singular H, rejected below.
  const Eigen::Matrix<double, 8, 1> h = a.partialPivLu().solve(b);
  Eigen::Matrix3d normalised;
  normalised << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  // Three collinear corners still give a solvable system, with a singular homography.
  if (!normalised.allFinite() ||
      std::abs(normalised.determinant()) <= 1e-10 * std::pow(normalised.norm(), 3)) {
    return std::nullopt;
  }
  Eigen::Matrix3d denormalise;
  denormalise << 1.0 / s, 0.0, centroid.x(), 0.0, 1.0 / s, centroid.y(), 0.0, 0.0, 1.0;
  const Eigen::Vector3d unit_to_metres(1.0 / half_size, 1.0 / half_size, 1.0);
  return Eigen::Matrix3d(denormalise * normalised * unit_to_metres.asDiagonal());
}

// The translation that best fits the corners for rotation r: for each corner P = r X,
// x (P_z + t_z) = P_x + t_x and y (P_z + t_z) = P_y + t_y, in least squares.
Eigen::Vector3d BestTranslation(const Eigen::Matrix3d& r, const Corners& corners,
                                const std::array<Eigen::Vector2d, 4>& image) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = r * corners[i];
    const Eigen::Vector3d row_x(1.0, 0.0, -image[i].x());
    const Eigen::Vector3d row_y(0.0, 1.0, -image[i].y());
    const double w_x = image[i].x() * p.z() - p.x();
    const double w_y = image[i].y() * p.z() - p.y();
    normal += row_x * row_x.transpose() + row_y * row_y.transpose();
    rhs += row_x * w_x + row_y * w_y;
  }
  return normal.ldlt().solve(rhs);
}

// IPPE: the two rotations of a plane whose homography to normalised image coordinates is h,
// from the homography's value v and Jacobian J at the plane's origin (the marker centre).
std::optional<std::array<Eigen::Matrix3d, 2>> IppeRotations(const Eigen::Matrix3d& h) {
  if (!(std::abs(h(2, 2)) > 0.0)) return std::nullopt;
  const Eigen::Vector2d v(h(0, 2) / h(2, 2), h(1, 2) / h(2, 2));
  Eigen::Matrix2d jacobian;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) jacobian(i, j) = (h(i, j) - v(i) * h(2, j)) / h(2, 2);
  }
  // R_v turns the optical axis onto the ray through v; B is the projection's Jacobian there.
  const Eigen::Matrix3d rv = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(),
                                                                Eigen::Vector3d(v.x(), v.y(), 1.0))
                                 .toRotationMatrix();
  Eigen::Matrix<double, 2, 3> project;
  project << 1.0, 0.0, -v.x(), 0.0, 1.0, -v.y();
  const Eigen::Matrix2d b = project * rv.leftCols<2>();
  if (!(std::abs(b.determinant()) > 1e-12)) return std::nullopt;
  const Eigen::Matrix2d a = b.inverse() * jacobian;
  // Its largest singular value γ in closed form; R22 = A / γ is the top-left block of the
  // rotation in R_v's frame, completed by b (b bᵀ = I − R22ᵀ R22) and the cross product.
  const double frobenius2 = a.squaredNorm();
  const double det = a.determinant();
  const double gamma = std::sqrt(
      0.5 * (frobenius2 + std::sqrt(std::max(0.0, frobenius2 * frobenius2 - 4.0 * det * det))));
  if (!(gamma > 0.0) || !std::isfinite(gamma)) return std::nullopt;
  const Eigen::Matrix2d r22 = a / gamma;
  const Eigen::Matrix2d rest = Eigen::Matrix2d::Identity() - r22.transpose() * r22;
  Eigen::Vector2d bottom(std::sqrt(std::max(0.0, rest(0, 0))),
                         std::sqrt(std::max(0.0, rest(1, 1))));
  if (rest(0, 1) < 0.0) bottom.y() = -bottom.y();
  std::array<Eigen::Matrix3d, 2> rotations;
  for (int k = 0; k < 2; ++k) {
    const double sign = k == 0 ? 1.0 : -1.0;
    Eigen::Matrix3d local;
    local.col(0) << r22(0, 0), r22(1, 0), sign * bottom.x();
    local.col(1) << r22(0, 1), r22(1, 1), sign * bottom.y();
    local.col(2) = local.col(0).cross(local.col(1));
    rotations[k] = rv * local;
  }
  return rotations;
}

struct Reprojection {
  Eigen::Matrix<double, 8, 1> residual;  // px, projected − given
  Eigen::Matrix<double, 8, 6> jacobian;  // d residual / d (rotation vector, translation)
  bool in_front = true;
};

// Residuals and their Jacobian for the perturbation R ← exp([ω]×) R, t ← t + δt.
Reprojection Reproject(const Eigen::Isometry3d& pose, const Corners& corners, const Pixels& pixels,
                       const PinholeIntrinsics& k) {
  Reprojection out;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d rotated = pose.linear() * corners[i];
    const Eigen::Vector3d p = rotated + pose.translation();
    if (p.z() <= kMinDepth) {
      out.in_front = false;
      return out;
    }
    const double inv_z = 1.0 / p.z();
    out.residual.segment<2>(2 * i) =
        Eigen::Vector2d(k.fx * p.x() * inv_z + k.cx, k.fy * p.y() * inv_z + k.cy) - pixels[i];
    Eigen::Matrix<double, 2, 3> d_projection;
    d_projection << k.fx * inv_z, 0.0, -k.fx * p.x() * inv_z * inv_z, 0.0, k.fy * inv_z,
        -k.fy * p.y() * inv_z * inv_z;
    Eigen::Matrix3d d_rotation;  // d p / d ω = −[R X]×
    d_rotation << 0.0, rotated.z(), -rotated.y(), -rotated.z(), 0.0, rotated.x(), rotated.y(),
        -rotated.x(), 0.0;
    out.jacobian.block<2, 3>(2 * i, 0) = d_projection * d_rotation;
    out.jacobian.block<2, 3>(2 * i, 3) = d_projection;
  }
  return out;
}

PlanarPoseCandidate Refine(Eigen::Isometry3d pose, const Corners& corners, const Pixels& pixels,
                           const PinholeIntrinsics& k) {
  Reprojection current = Reproject(pose, corners, pixels, k);
  if (!current.in_front || !current.residual.allFinite()) {
    return PlanarPoseCandidate{pose, std::numeric_limits<double>::infinity(), false};
  }
  for (int iteration = 0; iteration < kRefineIterations; ++iteration) {
    // Normal equations (coefficient-wise products: Eigen's GEMM path costs more at this size).
    const Eigen::Matrix<double, 6, 6> normal =
        current.jacobian.transpose().lazyProduct(current.jacobian);
    const Eigen::Matrix<double, 6, 1> gradient =
        current.jacobian.transpose().lazyProduct(current.residual);
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> cholesky(normal);
    if (cholesky.info() != Eigen::Success) break;
    const Eigen::Matrix<double, 6, 1> delta = cholesky.solve(-gradient);
    if (!delta.allFinite()) break;
    // The step, halved up to four times until it lowers the error (the far small marker's
    // error surface is a long flat valley in which a full step can overshoot).
    bool lowered = false;
    bool converged = false;  // the error fell by less than a part in 10^9
    double scale = 1.0;
    for (int halving = 0; halving < 5 && !lowered; ++halving, scale *= 0.5) {
      const Eigen::Matrix<double, 6, 1> step = scale * delta;
      Eigen::Isometry3d next = pose;
      const double angle = step.head<3>().norm();
      if (angle > 0.0) {
        next.linear() =
            Eigen::AngleAxisd(angle, step.head<3>() / angle).toRotationMatrix() * pose.linear();
      }
      next.translation() += step.tail<3>();
      Reprojection trial = Reproject(next, corners, pixels, k);
      if (trial.in_front && trial.residual.squaredNorm() < current.residual.squaredNorm()) {
        converged = trial.residual.squaredNorm() > (1.0 - 1e-9) * current.residual.squaredNorm();
        pose = next;
        current = std::move(trial);
        lowered = true;
      }
    }
    if (!lowered || converged || delta.norm() < 1e-10) break;
  }
  return PlanarPoseCandidate{pose, std::sqrt(current.residual.squaredNorm() / 4.0), true};
}

}  // namespace

std::optional<PlanarPoseCandidates> SolvePlanarPnpCandidates(const Pixels& pixels, double size_m,
                                                             const PinholeIntrinsics& k) {
  if (!(size_m > 0.0) || !std::isfinite(size_m) || !(k.fx > 0.0) || !(k.fy > 0.0) ||
      !std::isfinite(k.fx) || !std::isfinite(k.fy) || !std::isfinite(k.cx) ||
      !std::isfinite(k.cy)) {
    return std::nullopt;
  }
  std::array<Eigen::Vector2d, 4> image;  // normalised image coordinates
  for (int i = 0; i < 4; ++i) {
    if (!pixels[i].allFinite()) return std::nullopt;
    image[i] = Eigen::Vector2d((pixels[i].x() - k.cx) / k.fx, (pixels[i].y() - k.cy) / k.fy);
  }
  const std::optional<Eigen::Matrix3d> h = Homography(image, 0.5 * size_m);
  if (!h) return std::nullopt;
  const std::optional<std::array<Eigen::Matrix3d, 2>> rotations = IppeRotations(*h);
  if (!rotations) return std::nullopt;
  const Corners corners = MarkerCorners(size_m);
  PlanarPoseCandidates out;
  for (int c = 0; c < 2; ++c) {
    Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
    start.linear() = (*rotations)[c];
    start.translation() = BestTranslation(start.linear(), corners, image);
    if (!start.matrix().allFinite()) return std::nullopt;
    out.candidates[c] = Refine(start, corners, pixels, k);
  }
  auto better = [](const PlanarPoseCandidate& a, const PlanarPoseCandidate& b) {
    if (a.in_front != b.in_front) return a.in_front;
    return a.rms_error_px < b.rms_error_px;
  };
  if (better(out.candidates[1], out.candidates[0])) {
    std::swap(out.candidates[0], out.candidates[1]);
  }
  if (!out.candidates[0].in_front) return std::nullopt;
  return out;
}

std::optional<Eigen::Isometry3d> SolvePlanarPnp(const Pixels& pixels, double size_m,
                                                const PinholeIntrinsics& k,
                                                const PlanarPnpLimits& limits) {
  const std::optional<PlanarPoseCandidates> solved = SolvePlanarPnpCandidates(pixels, size_m, k);
  if (!solved) return std::nullopt;
  const PlanarPoseCandidate& chosen = solved->candidates[0];
  if (!limits.Admit(chosen)) return std::nullopt;
  return chosen.pose;
}

bool PlanarPnpLimits::Admit(const PlanarPoseCandidate& candidate) const {
  const double distance = candidate.pose.translation().norm();
  return candidate.in_front && distance >= min_distance_m && distance <= max_distance_m &&
         candidate.rms_error_px <= max_rms_px;
}

}  // namespace sortie::hw::sim
