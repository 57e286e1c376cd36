#include "hw/sim/planar_pnp.h"

#include <Eigen/SVD>
#include <cmath>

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

namespace {

Eigen::Matrix3d Orthonormal(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0.0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1.0;
    r = u * svd.matrixV().transpose();
  }
  return r;
}

Eigen::Matrix<double, 8, 1> Residual(const Eigen::Isometry3d& pose,
                                     const std::array<Eigen::Vector3d, 4>& corners,
                                     const std::array<Eigen::Vector2d, 4>& pixels,
                                     const PinholeIntrinsics& k, bool* valid) {
  Eigen::Matrix<double, 8, 1> r;
  *valid = true;
  for (int i = 0; i < 4; ++i) {
    const std::optional<Eigen::Vector2d> uv = k.Project(pose * corners[i]);
    if (!uv) {
      *valid = false;
      return r.setZero();
    }
    r.segment<2>(2 * i) = *uv - pixels[i];
  }
  return r;
}

Eigen::Isometry3d Perturbed(const Eigen::Isometry3d& pose, const Eigen::Matrix<double, 6, 1>& d) {
  Eigen::Isometry3d out = pose;
  const Eigen::Vector3d w = d.head<3>();
  if (w.norm() > 0.0) {
    out.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * pose.linear();
  }
  out.translation() += d.tail<3>();
  return out;
}

}  // namespace

std::optional<Eigen::Isometry3d> SolvePlanarPnp(const std::array<Eigen::Vector2d, 4>& pixels,
                                                double size_m, const PinholeIntrinsics& k) {
  const std::array<Eigen::Vector3d, 4> corners = MarkerCorners(size_m);
  // DLT: normalised image point x ~ H (X, Y, 1).
  Eigen::Matrix<double, 8, 9> a;
  for (int i = 0; i < 4; ++i) {
    const double x = (pixels[i].x() - k.cx) / k.fx;
    const double y = (pixels[i].y() - k.cy) / k.fy;
    const double X = corners[i].x(), Y = corners[i].y();
    a.row(2 * i) << X, Y, 1.0, 0.0, 0.0, 0.0, -x * X, -x * Y, -x;
    a.row(2 * i + 1) << 0.0, 0.0, 0.0, X, Y, 1.0, -y * X, -y * Y, -y;
  }
  const Eigen::JacobiSVD<Eigen::Matrix<double, 8, 9>> svd(a, Eigen::ComputeFullV);
  if (svd.singularValues()(7) < 1e-12) return std::nullopt;  // collinear corners
  const Eigen::Matrix<double, 9, 1> h = svd.matrixV().col(8);
  Eigen::Matrix3d hm;
  hm << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  const double scale = 2.0 / (hm.col(0).norm() + hm.col(1).norm());
  hm *= scale;
  if (hm(2, 2) < 0.0) hm = -hm;  // the marker in front of the camera: t.z > 0
  Eigen::Matrix3d r;
  r.col(0) = hm.col(0);
  r.col(1) = hm.col(1);
  r.col(2) = hm.col(0).cross(hm.col(1));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Orthonormal(r);
  pose.translation() = hm.col(2);

  // Gauss-Newton on the reprojection error (numeric Jacobian, 6 parameters).
  for (int iteration = 0; iteration < 10; ++iteration) {
    bool valid = true;
    const Eigen::Matrix<double, 8, 1> r0 = Residual(pose, corners, pixels, k, &valid);
    if (!valid) return std::nullopt;
    Eigen::Matrix<double, 8, 6> jacobian;
    for (int j = 0; j < 6; ++j) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      const double step = j < 3 ? 1e-6 : 1e-6 * std::max(1.0, pose.translation().norm());
      d(j) = step;
      bool ok = true;
      jacobian.col(j) = (Residual(Perturbed(pose, d), corners, pixels, k, &ok) - r0) / step;
      if (!ok) return std::nullopt;
    }
    const Eigen::Matrix<double, 6, 1> delta =
        (jacobian.transpose() * jacobian).ldlt().solve(-jacobian.transpose() * r0);
    if (!delta.allFinite()) return std::nullopt;
    pose = Perturbed(pose, delta);
    if (delta.norm() < 1e-10) break;
  }
  if (!pose.matrix().allFinite() || pose.translation().z() <= 0.0) return std::nullopt;
  return pose;
}

}  // namespace sortie::hw::sim
