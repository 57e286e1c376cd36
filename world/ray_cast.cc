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
  for (int i = 0; i < 3; ++i) {
    parallel_[i] = std::abs(direction_(i)) < 1e-12;
    inverse_(i) = parallel_[i] ? 0.0 : 1.0 / direction_(i);
  }
}

bool SightTest::Near(const std::optional<LineSpan>& grown) const {
  // Beside it, behind the start, or entered only beyond the limit: it cannot block.
  return grown && grown->exit >= 0.0 && grown->enter <= reach_;
}

namespace {

bool AxisAligned(const Eigen::Matrix3d& rotation) {
  // A signed permutation: every column has one entry of magnitude 1 (within rounding).
  for (int j = 0; j < 3; ++j) {
    if (rotation.col(j).cwiseAbs().maxCoeff() < 1.0 - 1e-12) return false;
  }
  return true;
}

// The parameters [enter, exit] at which the line from `p` (relative to an axis-aligned box's
// centre) along the direction whose componentwise inverse is `inverse` lies inside the box of
// half extents `half`; empty (enter > exit) where it misses. `parallel[i]`: the direction has no
// i component (its inverse is 0 there).
LineSpan AlignedSlabs(const Eigen::Vector3d& p, const Eigen::Vector3d& half,
                      const bool (&parallel)[3], const Eigen::Vector3d& inverse) {
  LineSpan span{-kInfinity, kInfinity};
  for (int i = 0; i < 3; ++i) {
    if (parallel[i]) {
      if (std::abs(p(i)) > half(i)) return {kInfinity, -kInfinity};
      continue;
    }
    double s0 = (-half(i) - p(i)) * inverse(i);
    double s1 = (half(i) - p(i)) * inverse(i);
    if (s0 > s1) std::swap(s0, s1);
    span.enter = std::max(span.enter, s0);
    span.exit = std::min(span.exit, s1);
  }
  return span;
}

}  // namespace

void SightTest::Box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) {
  if (blocked_) return;
  if (pose.linear().isIdentity(0.0)) {
    AlignedBox(pose.translation(), half);
    return;
  }
  const bool aligned = AxisAligned(pose.linear());
  const double band = aligned ? kSightBand : kRoughBand;
  const std::optional<LineSpan> grown =
      BoxLineSpan(pose, half + Eigen::Vector3d::Constant(band), from_, direction_);
  if (!Near(grown)) return;
  // Tilted, or starting inside or on it (Bullet's convex cast skips a shape it starts in).
  if (!aligned || grown->enter <= 0.0) {
    unsure_ = true;
    return;
  }
  const std::optional<LineSpan> shrunk =
      BoxLineSpan(pose, half - Eigen::Vector3d::Constant(kSightBand), from_, direction_);
  if (shrunk && shrunk->enter < limit_ - kSightBand) {
    blocked_ = true;
  } else {
    unsure_ = true;  // a graze, or entered within the band of the limit
  }
}

void SightTest::AlignedBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
  if (blocked_) return;
  // The slab method in the world frame, grown by the band, then shrunk by it.
  const Eigen::Vector3d p = from_ - centre;
  const Eigen::Vector3d band = Eigen::Vector3d::Constant(kSightBand);
  const LineSpan grown = AlignedSlabs(p, half + band, parallel_, inverse_);
  if (grown.enter > grown.exit || grown.exit < 0.0 || grown.enter > reach_) return;
  if (grown.enter <= 0.0) {
    unsure_ = true;  // starting inside or on it
    return;
  }
  if ((half - band).minCoeff() <= 0.0) {
    unsure_ = true;
    return;
  }
  // Through the shrunk box before the limit: blocked for certain; else a graze or an entry
  // within the band of the limit, left to the ray.
  const LineSpan shrunk = AlignedSlabs(p, half - band, parallel_, inverse_);
  const double enter = shrunk.enter, exit = shrunk.exit;
  if (enter <= exit && enter < limit_ - kSightBand) {
    blocked_ = true;
  } else {
    unsure_ = true;  // a graze, or entered within the band of the limit
  }
}

void SightTest::Cylinder(const Eigen::Isometry3d& pose, double radius, double half_length,
                         double /*margin*/) {
  if (blocked_) return;
  if (Near(CylinderLineSpan(pose, radius + kCurvedBand, half_length + kCurvedBand, from_,
                            direction_))) {
    unsure_ = true;
  }
}

void SightTest::Capsule(const Eigen::Isometry3d& pose, double radius, double half_length) {
  if (blocked_) return;
  if (Near(CapsuleLineSpan(pose, radius + kCurvedBand, half_length, from_, direction_))) {
    unsure_ = true;
  }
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
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bounds;
  bounds.reserve(solids_.size());
  for (const StaticSurfaces::Solid& solid : solids_) {
    const Eigen::Vector3d half = solid.pose.linear().cwiseAbs() * solid.shape.LocalHalfExtents();
    const Eigen::Vector3d low = solid.pose.translation() - half;
    const Eigen::Vector3d high = solid.pose.translation() + half;
    bounds.emplace_back(low - Eigen::Vector3d::Constant(kRegistrationPad),
                        high + Eigen::Vector3d::Constant(kRegistrationPad));
    all_low = all_low.cwiseMin(low);
    all_high = all_high.cwiseMax(high);
  }
  aligned_.reserve(solids_.size());
  for (const StaticSurfaces::Solid& solid : solids_) {
    aligned_.push_back(solid.shape.kind == ShapeKind::kBox && solid.pose.linear().isIdentity(0.0));
  }
  origin_ = all_low;
  const Eigen::Vector3d extent = all_high - all_low;
  const auto cells_along = [&](double length) {
    return std::max(1, static_cast<int>(std::ceil(length / cell_ + 1e-9)));
  };
  while (static_cast<double>(cells_along(extent.x())) * cells_along(extent.y()) *
             cells_along(extent.z()) >
         static_cast<double>(kMaxCells)) {
    cell_ *= 2.0;
  }
  size_ =
      Eigen::Vector3i(cells_along(extent.x()), cells_along(extent.y()), cells_along(extent.z()));
  const auto cells_of = [&](const Eigen::Vector3d& low, const Eigen::Vector3d& high,
                            Eigen::Vector3i& first, Eigen::Vector3i& last) {
    for (int a = 0; a < 3; ++a) {
      first(a) =
          std::clamp(static_cast<int>(std::floor((low(a) - origin_(a)) / cell_)), 0, size_(a) - 1);
      last(a) =
          std::clamp(static_cast<int>(std::floor((high(a) - origin_(a)) / cell_)), 0, size_(a) - 1);
    }
  };
  const std::size_t cell_count = static_cast<std::size_t>(size_.x()) * size_.y() * size_.z();
  const auto index = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(z) * size_.y() + y) * size_.x() + x;
  };
  // Solids covering many cells (the floor, the walls) are looked at once per segment.
  std::vector<bool> large(bounds.size(), false);
  std::vector<int> counts(cell_count, 0);
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    Eigen::Vector3i first, last;
    cells_of(bounds[i].first, bounds[i].second, first, last);
    const Eigen::Vector3i span = last - first + Eigen::Vector3i::Ones();
    if (static_cast<std::int64_t>(span.x()) * span.y() * span.z() > kLargeCells) {
      large[i] = true;
      large_.push_back(static_cast<int>(i));
      continue;
    }
    for (int z = first.z(); z <= last.z(); ++z) {
      for (int y = first.y(); y <= last.y(); ++y) {
        for (int x = first.x(); x <= last.x(); ++x) ++counts[index(x, y, z)];
      }
    }
  }
  cell_start_.assign(cell_count + 1, 0);
  for (std::size_t c = 0; c < cell_count; ++c) cell_start_[c + 1] = cell_start_[c] + counts[c];
  cell_solids_.assign(static_cast<std::size_t>(cell_start_.back()), 0);
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    if (large[i]) continue;
    Eigen::Vector3i first, last;
    cells_of(bounds[i].first, bounds[i].second, first, last);
    for (int z = first.z(); z <= last.z(); ++z) {
      for (int y = first.y(); y <= last.y(); ++y) {
        for (int x = first.x(); x <= last.x(); ++x) {
          cell_solids_[static_cast<std::size_t>(fill[index(x, y, z)]++)] = static_cast<int>(i);
        }
      }
    }
  }
}

void StaticSight::FoldSolid(int index, SightTest& test) const {
  const StaticSurfaces::Solid& solid = solids_[static_cast<std::size_t>(index)];
  if (aligned_[static_cast<std::size_t>(index)]) {
    test.AlignedBox(solid.pose.translation(), solid.shape.half_extents);
    return;
  }
  test.Solid(solid.shape, solid.pose, solid.margin);
}

void StaticSight::Fold(SightTest& test) const {
  if (solids_.empty()) return;
  for (int i : large_) {
    FoldSolid(i, test);
    if (test.blocked()) return;
  }
  // The segment in grid units, u in [0, 1] over the part of it that can matter.
  const double reach = std::max(test.reach(), 0.0);
  const Eigen::Vector3d g0 = (test.from() - origin_) / cell_;
  const Eigen::Vector3d g1 = (test.from() + reach * test.direction() - origin_) / cell_;
  const Eigen::Vector3d dg = g1 - g0;
  // Clip to the grid grown by the registration pad (solids are registered within it).
  const double pad = kRegistrationPad / cell_;
  LineSpan u{0.0, 1.0};
  for (int a = 0; a < 3; ++a) {
    if (!ClipSlab(g0(a), dg(a), -pad, size_(a) + pad, u)) return;
  }
  const Eigen::Vector3d start = g0 + u.enter * dg;
  const Eigen::Vector3d end = g0 + u.exit * dg;
  // A 3-D grid walk (Amanatides and Woo): per axis the cell, the last cell, the step, the u of
  // the next boundary and the u between boundaries. It visits the cells from start to end.
  Eigen::Vector3i cell, last, step;
  Eigen::Vector3d next, each;
  for (int a = 0; a < 3; ++a) {
    cell(a) = std::clamp(static_cast<int>(std::floor(start(a))), 0, size_(a) - 1);
    last(a) = std::clamp(static_cast<int>(std::floor(end(a))), 0, size_(a) - 1);
    if (dg(a) > 0.0) {
      step(a) = 1;
      next(a) = (cell(a) + 1 - g0(a)) / dg(a);
      each(a) = 1.0 / dg(a);
    } else if (dg(a) < 0.0) {
      step(a) = -1;
      next(a) = (cell(a) - g0(a)) / dg(a);
      each(a) = -1.0 / dg(a);
    } else {
      step(a) = 0;
      next(a) = kInfinity;
      each(a) = kInfinity;
    }
  }
  for (;;) {
    const std::size_t c =
        (static_cast<std::size_t>(cell.z()) * size_.y() + cell.y()) * size_.x() + cell.x();
    for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      FoldSolid(cell_solids_[static_cast<std::size_t>(k)], test);
      if (test.blocked()) return;
    }
    int axis = -1;
    for (int a = 0; a < 3; ++a) {
      if (cell(a) != last(a) && (axis < 0 || next(a) < next(axis))) axis = a;
    }
    if (axis < 0) return;
    cell(axis) += step(axis);
    next(axis) += each(axis);
  }
}

}  // namespace sortie::world
