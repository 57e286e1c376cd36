#include "world/surface_height.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sortie::world {
namespace {

// The world-frame bounding box of a shape at a pose.
void WorldBounds(const Shape& shape, const Eigen::Isometry3d& pose, Eigen::Vector3d& low,
                 Eigen::Vector3d& high) {
  const Eigen::Vector3d half = pose.linear().cwiseAbs() * shape.LocalHalfExtents();
  low = pose.translation() - half;
  high = pose.translation() + half;
}

// Whether a cylinder's axis (its frame's z, as btCylinderShapeZ) is vertical.
bool VerticalAxis(const Eigen::Isometry3d& pose) {
  return std::abs(pose.linear()(2, 2)) >= 1.0 - 1e-12;
}

}  // namespace

std::optional<VerticalSpan> BoxVerticalSpan(const Eigen::Isometry3d& pose,
                                            const Eigen::Vector3d& half, double x, double y) {
  // The line x, y, z = t in the box frame: a + t d.
  const Eigen::Matrix3d& r = pose.linear();
  const Eigen::Vector3d offset(x - pose.translation().x(), y - pose.translation().y(),
                               -pose.translation().z());
  const Eigen::Vector3d a = r.transpose() * offset;
  const Eigen::Vector3d d = r.row(2).transpose();  // R^T e_z
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d(i)) < 1e-12) {
      if (std::abs(a(i)) > half(i)) return std::nullopt;
      continue;
    }
    double t0 = (-half(i) - a(i)) / d(i);
    double t1 = (half(i) - a(i)) / d(i);
    if (t0 > t1) std::swap(t0, t1);
    low = std::max(low, t0);
    high = std::min(high, t1);
    if (low > high) return std::nullopt;
  }
  return VerticalSpan{low, high};
}

void FoldSpan(const VerticalSpan& span, double from_z, double range, SurfaceLook& look) {
  if (span.low > from_z) return;  // above the point
  if (span.high >= from_z) {
    look.exact = false;  // the point is inside (or on the top face of) the solid
    return;
  }
  const double height = from_z - span.high;
  if (height <= range) look.height = std::min(look.height, height);
}

StaticSurfaces::StaticSurfaces(std::vector<Solid> solids, double cell)
    : solids_(std::move(solids)), cell_(cell) {
  if (solids_.empty()) return;
  Eigen::Vector3d all_low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d all_high = -all_low;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bounds;
  bounds.reserve(solids_.size());
  for (const Solid& solid : solids_) {
    Eigen::Vector3d low, high;
    WorldBounds(solid.shape, solid.pose, low, high);
    bounds.emplace_back(low, high);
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
  // Two passes (count, then fill) into one CSR array.
  const auto cells_of = [&](const Eigen::Vector3d& low, const Eigen::Vector3d& high, int& c0,
                            int& c1, int& r0, int& r1) {
    c0 = std::clamp(static_cast<int>(std::floor((low.x() - origin_.x()) / cell_)), 0, columns_ - 1);
    c1 =
        std::clamp(static_cast<int>(std::floor((high.x() - origin_.x()) / cell_)), 0, columns_ - 1);
    r0 = std::clamp(static_cast<int>(std::floor((low.y() - origin_.y()) / cell_)), 0, rows_ - 1);
    r1 = std::clamp(static_cast<int>(std::floor((high.y() - origin_.y()) / cell_)), 0, rows_ - 1);
  };
  const std::size_t cell_count = static_cast<std::size_t>(columns_) * rows_;
  std::vector<int> counts(cell_count + 1, 0);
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

std::vector<StaticSurfaces::Solid> StaticSurfaces::OctomapSolids(const octomap::OcTree& octree) {
  std::vector<Solid> solids;
  for (auto it = octree.begin_leafs(), end = octree.end_leafs(); it != end; ++it) {
    if (!octree.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    Solid solid;
    solid.shape = Shape::Box(Eigen::Vector3d::Constant(it.getSize()));
    solid.pose = Eigen::Isometry3d::Identity();
    solid.pose.translation() = Eigen::Vector3d(c.x(), c.y(), c.z());
    solids.push_back(solid);
  }
  return solids;
}

SurfaceLook StaticSurfaces::Look(const Eigen::Vector3d& from, double range) const {
  SurfaceLook look;
  look.height = std::numeric_limits<double>::infinity();
  if (solids_.empty()) return look;
  const double column = std::floor((from.x() - origin_.x()) / cell_);
  const double row = std::floor((from.y() - origin_.y()) / cell_);
  if (!(column >= 0.0 && column < columns_ && row >= 0.0 && row < rows_)) return look;
  const std::size_t cell = static_cast<std::size_t>(row) * static_cast<std::size_t>(columns_) +
                           static_cast<std::size_t>(column);
  for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
    const Solid& solid =
        solids_[static_cast<std::size_t>(cell_solids_[static_cast<std::size_t>(k)])];
    const Eigen::Vector3d& centre = solid.pose.translation();
    switch (solid.shape.kind) {
      case ShapeKind::kBox:
        if (const auto span =
                BoxVerticalSpan(solid.pose, solid.shape.half_extents, from.x(), from.y())) {
          FoldSpan(*span, from.z(), range, look);
        }
        break;
      case ShapeKind::kCylinder:
        if (VerticalAxis(solid.pose)) {
          const double radial = std::hypot(from.x() - centre.x(), from.y() - centre.y());
          if (radial > solid.shape.radius + 1e-9) break;  // beside it
          if (radial >= solid.shape.radius - solid.margin - 1e-9) {
            look.exact = false;  // the rim, rounded by the margin
            break;
          }
          const double half = 0.5 * solid.shape.length;
          FoldSpan({centre.z() - half, centre.z() + half}, from.z(), range, look);
          break;
        }
        [[fallthrough]];
      default: {
        Eigen::Vector3d low, high;
        WorldBounds(solid.shape, solid.pose, low, high);
        if (from.x() >= low.x() && from.x() <= high.x() && from.y() >= low.y() &&
            from.y() <= high.y() && low.z() <= from.z() && high.z() >= from.z() - range) {
          look.exact = false;
        }
        break;
      }
    }
    if (!look.exact) return look;
  }
  return look;
}

}  // namespace sortie::world
