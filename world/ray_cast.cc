#include "world/ray_cast.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sortie::world {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Intersects `span` with the slab lo <= p + s q <= hi of one coordinate; false when empty.
bool ClipSlab(double p, double q, double lo, double hi, LineSpan& span) {
  if (std::abs(q) < 1e-12) return p >= lo && p <= hi;
  double s0 = (lo - p) / q;
  double s1 = (hi - p) / q;
  if (s0 > s1) std::swap(s0, s1);
  span.enter = std::max(span.enter, s0);
  span.exit = std::min(span.exit, s1);
  return span.enter <= span.exit;
}

// The line p + s q (q unit) inside the sphere of `radius` about the origin.
std::optional<LineSpan> SphereSpan(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                   double radius) {
  const double b = p.dot(q);
  const double c = p.squaredNorm() - radius * radius;
  const double discriminant = b * b - q.squaredNorm() * c;
  if (discriminant < 0.0) return std::nullopt;
  const double root = std::sqrt(discriminant);
  const double a = q.squaredNorm();
  return LineSpan{(-b - root) / a, (-b + root) / a};
}

}  // namespace

std::optional<LineSpan> BoxLineSpan(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half,
                                    const Eigen::Vector3d& a, const Eigen::Vector3d& d) {
  if ((half.array() <= 0.0).any()) return std::nullopt;
  const Eigen::Matrix3d& r = pose.linear();
  const Eigen::Vector3d p = r.transpose() * (a - pose.translation());
  const Eigen::Vector3d q = r.transpose() * d;
  LineSpan span{-kInfinity, kInfinity};
  for (int i = 0; i < 3; ++i) {
    if (!ClipSlab(p(i), q(i), -half(i), half(i), span)) return std::nullopt;
  }
  return span;
}

std::optional<LineSpan> CylinderLineSpan(const Eigen::Isometry3d& pose, double radius,
                                         double half_length, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& d) {
  if (radius <= 0.0 || half_length <= 0.0) return std::nullopt;
  const Eigen::Matrix3d& r = pose.linear();
  const Eigen::Vector3d p = r.transpose() * (a - pose.translation());
  const Eigen::Vector3d q = r.transpose() * d;
  LineSpan span{-kInfinity, kInfinity};
  if (!ClipSlab(p.z(), q.z(), -half_length, half_length, span)) return std::nullopt;
  // The side: |(p + s q)_xy|^2 = radius^2.
  const double qa = q.x() * q.x() + q.y() * q.y();
  const double qb = p.x() * q.x() + p.y() * q.y();
  const double qc = p.x() * p.x() + p.y() * p.y() - radius * radius;
  if (qa < 1e-24) {
    if (qc > 0.0) return std::nullopt;  // parallel to the axis, outside
    return span;
  }
  const double discriminant = qb * qb - qa * qc;
  if (discriminant < 0.0) return std::nullopt;
  const double root = std::sqrt(discriminant);
  span.enter = std::max(span.enter, (-qb - root) / qa);
  span.exit = std::min(span.exit, (-qb + root) / qa);
  if (span.enter > span.exit) return std::nullopt;
  return span;
}

std::optional<LineSpan> CapsuleLineSpan(const Eigen::Isometry3d& pose, double radius,
                                        double half_length, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& d) {
  if (radius <= 0.0) return std::nullopt;
  const Eigen::Matrix3d& r = pose.linear();
  const Eigen::Vector3d p = r.transpose() * (a - pose.translation());
  const Eigen::Vector3d q = r.transpose() * d;
  // A capsule is convex: the line's span is the hull of its spans in the cylinder and the caps.
  std::optional<LineSpan> hull;
  const auto merge = [&hull](const std::optional<LineSpan>& span) {
    if (!span) return;
    if (!hull) {
      hull = span;
      return;
    }
    hull->enter = std::min(hull->enter, span->enter);
    hull->exit = std::max(hull->exit, span->exit);
  };
  merge(CylinderLineSpan(Eigen::Isometry3d::Identity(), radius, half_length, p, q));
  merge(SphereSpan(p - Eigen::Vector3d(0.0, 0.0, half_length), q, radius));
  if (half_length > 0.0) merge(SphereSpan(p + Eigen::Vector3d(0.0, 0.0, half_length), q, radius));
  return hull;
}

SightTest::SightTest(const Eigen::Vector3d& from, const Eigen::Vector3d& target, double tolerance)
    : from_(from) {
  const Eigen::Vector3d segment = target - from;
  const double length = segment.norm();
  direction_ = length > 0.0 ? Eigen::Vector3d(segment / length) : Eigen::Vector3d::UnitX();
  limit_ = length - tolerance;
  reach_ = limit_ + kSightBand;
}

void SightTest::Fold(const std::optional<LineSpan>& grown, const std::optional<LineSpan>& shrunk_a,
                     const std::optional<LineSpan>& shrunk_b) {
  if (blocked_) return;
  // Beside it, behind the start, or entered only beyond the limit: it cannot block.
  if (!grown || grown->exit < 0.0 || grown->enter > reach_) return;
  // Starting inside or on it: Bullet's convex cast skips a shape it starts in.
  if (grown->enter <= 0.0) {
    unsure_ = true;
    return;
  }
  for (const std::optional<LineSpan>* shrunk : {&shrunk_a, &shrunk_b}) {
    if (*shrunk && (*shrunk)->enter < limit_ - kSightBand) {
      blocked_ = true;
      return;
    }
  }
  unsure_ = true;  // a graze, or entered within the band of the limit
}

bool AxisAligned(const Eigen::Matrix3d& rotation) {
  // A signed permutation: every column has one entry of magnitude 1 (within rounding).
  for (int j = 0; j < 3; ++j) {
    if (rotation.col(j).cwiseAbs().maxCoeff() < 1.0 - 1e-12) return false;
  }
  return true;
}

void SightTest::Rough(const std::optional<LineSpan>& grown) {
  if (blocked_) return;
  if (!grown || grown->exit < 0.0 || grown->enter > reach_) return;
  unsure_ = true;
}

void SightTest::Box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) {
  if (!AxisAligned(pose.linear())) {
    Rough(BoxLineSpan(pose, half + Eigen::Vector3d::Constant(kRoughBand), from_, direction_));
    return;
  }
  const Eigen::Vector3d band = Eigen::Vector3d::Constant(kSightBand);
  Fold(BoxLineSpan(pose, half + band, from_, direction_),
       BoxLineSpan(pose, half - band, from_, direction_), std::nullopt);
}

void SightTest::Cylinder(const Eigen::Isometry3d& pose, double radius, double half_length,
                         double /*margin*/) {
  Rough(CylinderLineSpan(pose, radius + kCurvedBand, half_length + kCurvedBand, from_, direction_));
}

void SightTest::Capsule(const Eigen::Isometry3d& pose, double radius, double half_length) {
  Rough(CapsuleLineSpan(pose, radius + kCurvedBand, half_length, from_, direction_));
}

void SightTest::Solid(const Shape& shape, const Eigen::Isometry3d& pose, double margin) {
  switch (shape.kind) {
    case ShapeKind::kBox:
      Box(pose, shape.half_extents);
      return;
    case ShapeKind::kCylinder:
      Cylinder(pose, shape.radius, 0.5 * shape.length, margin);
      return;
    case ShapeKind::kSphere:
      Capsule(pose, shape.radius, 0.0);
      return;
    case ShapeKind::kCapsule:
      Capsule(pose, shape.radius, 0.5 * shape.length);
      return;
  }
  unsure_ = true;
}

StaticSight::StaticSight(std::vector<StaticSurfaces::Solid> solids, double cell)
    : solids_(std::move(solids)), cell_(cell) {
  if (solids_.empty()) return;
  Eigen::Vector3d all_low = Eigen::Vector3d::Constant(kInfinity);
  Eigen::Vector3d all_high = -all_low;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> bounds;
  bounds.reserve(solids_.size());
  for (const StaticSurfaces::Solid& solid : solids_) {
    const Eigen::Vector3d half = solid.pose.linear().cwiseAbs() * solid.shape.LocalHalfExtents();
    const Eigen::Vector3d low = solid.pose.translation() - half;
    const Eigen::Vector3d high = solid.pose.translation() + half;
    bounds.emplace_back(low.head<2>() - Eigen::Vector2d::Constant(kRegistrationPad),
                        high.head<2>() + Eigen::Vector2d::Constant(kRegistrationPad));
    all_low = all_low.cwiseMin(low);
    all_high = all_high.cwiseMax(high);
  }
  origin_ = all_low.head<2>();
  const Eigen::Vector2d extent = (all_high - all_low).head<2>();
  while (std::ceil(extent.x() / cell_ + 1e-9) * std::ceil(extent.y() / cell_ + 1e-9) >
         static_cast<double>(kMaxCells)) {
    cell_ *= 2.0;
  }
  columns_ = std::max(1, static_cast<int>(std::ceil(extent.x() / cell_ + 1e-9)));
  rows_ = std::max(1, static_cast<int>(std::ceil(extent.y() / cell_ + 1e-9)));
  const auto cells_of = [&](const Eigen::Vector2d& low, const Eigen::Vector2d& high, int& c0,
                            int& c1, int& r0, int& r1) {
    c0 = std::clamp(static_cast<int>(std::floor((low.x() - origin_.x()) / cell_)), 0, columns_ - 1);
    c1 =
        std::clamp(static_cast<int>(std::floor((high.x() - origin_.x()) / cell_)), 0, columns_ - 1);
    r0 = std::clamp(static_cast<int>(std::floor((low.y() - origin_.y()) / cell_)), 0, rows_ - 1);
    r1 = std::clamp(static_cast<int>(std::floor((high.y() - origin_.y()) / cell_)), 0, rows_ - 1);
  };
  const std::size_t cell_count = static_cast<std::size_t>(columns_) * rows_;
  std::vector<int> counts(cell_count, 0);
  for (const auto& [low, high] : bounds) {
    int c0, c1, r0, r1;
    cells_of(low, high, c0, c1, r0, r1);
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) ++counts[static_cast<std::size_t>(r * columns_ + c)];
    }
  }
  cell_start_.assign(cell_count + 1, 0);
  for (std::size_t c = 0; c < cell_count; ++c) cell_start_[c + 1] = cell_start_[c] + counts[c];
  cell_solids_.assign(static_cast<std::size_t>(cell_start_.back()), 0);
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    int c0, c1, r0, r1;
    cells_of(bounds[i].first, bounds[i].second, c0, c1, r0, r1);
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        cell_solids_[static_cast<std::size_t>(fill[static_cast<std::size_t>(r * columns_ + c)]++)] =
            static_cast<int>(i);
      }
    }
  }
}

void StaticSight::FoldCell(int column, int row, SightTest& test) const {
  const std::size_t cell = static_cast<std::size_t>(row) * static_cast<std::size_t>(columns_) +
                           static_cast<std::size_t>(column);
  for (int k = cell_start_[cell]; k < cell_start_[cell + 1] && !test.blocked(); ++k) {
    const StaticSurfaces::Solid& solid =
        solids_[static_cast<std::size_t>(cell_solids_[static_cast<std::size_t>(k)])];
    test.Solid(solid.shape, solid.pose, solid.margin);
  }
}

void StaticSight::Fold(SightTest& test) const {
  if (solids_.empty()) return;
  // The ground track in grid units, u in [0, 1] over the part of the segment that can matter.
  const double reach = std::max(test.reach(), 0.0);
  const Eigen::Vector2d g0 = (test.from().head<2>() - origin_) / cell_;
  const Eigen::Vector2d g1 =
      (test.from().head<2>() + reach * test.direction().head<2>() - origin_) / cell_;
  const Eigen::Vector2d dg = g1 - g0;
  // Clip to the grid grown by the registration pad (solids are registered within it).
  const double pad = kRegistrationPad / cell_;
  LineSpan u{0.0, 1.0};
  if (!ClipSlab(g0.x(), dg.x(), -pad, columns_ + pad, u) ||
      !ClipSlab(g0.y(), dg.y(), -pad, rows_ + pad, u)) {
    return;
  }
  const Eigen::Vector2d start = g0 + u.enter * dg;
  const Eigen::Vector2d end = g0 + u.exit * dg;
  int column = std::clamp(static_cast<int>(std::floor(start.x())), 0, columns_ - 1);
  int row = std::clamp(static_cast<int>(std::floor(start.y())), 0, rows_ - 1);
  const int last_column = std::clamp(static_cast<int>(std::floor(end.x())), 0, columns_ - 1);
  const int last_row = std::clamp(static_cast<int>(std::floor(end.y())), 0, rows_ - 1);
  // A 2-D grid walk (Amanatides and Woo): the next column / row boundary's u, and the step.
  const auto setup = [](double g, double delta, int index, int& step, double& next, double& each) {
    if (delta > 0.0) {
      step = 1;
      next = (index + 1 - g) / delta;
      each = 1.0 / delta;
    } else if (delta < 0.0) {
      step = -1;
      next = (index - g) / delta;
      each = -1.0 / delta;
    } else {
      step = 0;
      next = kInfinity;
      each = kInfinity;
    }
  };
  int step_column, step_row;
  double next_column, next_row, each_column, each_row;
  setup(g0.x(), dg.x(), column, step_column, next_column, each_column);
  setup(g0.y(), dg.y(), row, step_row, next_row, each_row);
  for (;;) {
    FoldCell(column, row, test);
    if (test.blocked()) return;
    const bool more_columns = column != last_column;
    const bool more_rows = row != last_row;
    if (!more_columns && !more_rows) return;
    if (more_columns && (!more_rows || next_column <= next_row)) {
      column += step_column;
      next_column += each_column;
    } else {
      row += step_row;
      next_row += each_row;
    }
  }
}

}  // namespace sortie::world
