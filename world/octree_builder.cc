#include "world/octree_builder.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sortie::world {
namespace {

// `shape_from_world`: the inverse of the shape's pose.
bool Contains(const Shape& shape, const Eigen::Isometry3d& shape_from_world,
              const Eigen::Vector3d& point) {
  const Eigen::Vector3d local = shape_from_world * point;
  switch (shape.kind) {
    case ShapeKind::kBox:
      return (local.cwiseAbs().array() <= shape.half_extents.array()).all();
    case ShapeKind::kSphere:
      return local.norm() <= shape.radius;
    case ShapeKind::kCylinder:
      return std::abs(local.z()) <= 0.5 * shape.length && local.head<2>().norm() <= shape.radius;
    case ShapeKind::kCapsule: {
      const double z = std::clamp(local.z(), -0.5 * shape.length, 0.5 * shape.length);
      return (local - Eigen::Vector3d(0, 0, z)).norm() <= shape.radius;
    }
  }
  return false;
}

}  // namespace

std::uint64_t CountCandidateCells(const StaticObject& object, double resolution) {
  const Aabb box = ComputeAabb(object.shape, object.pose);
  constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t cells = 1;
  for (int axis = 0; axis < 3; ++axis) {
    const double extent = std::floor((box.max[axis] - box.min[axis]) / resolution) + 1.0;
    if (!(extent < 1e6)) return kSaturated;  // also NaN
    const auto count = static_cast<std::uint64_t>(extent);
    if (cells > kSaturated / count) return kSaturated;
    cells *= count;
  }
  return cells;
}

bool FitsOctreeRange(const StaticObject& object, double resolution) {
  // OctoMap addresses keys 0..65535 around the origin: coordinates in (-32768, 32768) cells.
  const double limit = 32767.0 * resolution;
  const Aabb box = ComputeAabb(object.shape, object.pose);
  return (box.min.array() > -limit).all() && (box.max.array() < limit).all();
}

std::unique_ptr<octomap::OcTree> BuildOctree(const std::vector<StaticObject>& objects,
                                             double resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("octree resolution must be positive and finite");
  }
  std::uint64_t total_cells = 0;
  for (const StaticObject& object : objects) {
    if (!FitsOctreeRange(object, resolution)) {
      throw std::invalid_argument("object " + object.name + " lies outside the octree's range");
    }
    total_cells += std::min(CountCandidateCells(object, resolution), kMaxGeneratedOctreeCells + 1);
    if (total_cells > kMaxGeneratedOctreeCells) {
      throw std::invalid_argument("the objects cover more than " +
                                  std::to_string(kMaxGeneratedOctreeCells) + " octree cells");
    }
  }
  auto tree = std::make_unique<octomap::OcTree>(resolution);
  for (const StaticObject& object : objects) {
    const Aabb box = ComputeAabb(object.shape, object.pose);
    octomap::OcTreeKey min_key;
    octomap::OcTreeKey max_key;
    if (!tree->coordToKeyChecked(box.min.x(), box.min.y(), box.min.z(), min_key) ||
        !tree->coordToKeyChecked(box.max.x(), box.max.y(), box.max.z(), max_key)) {
      throw std::invalid_argument("object " + object.name + " lies outside the octree's range");
    }
    const Eigen::Isometry3d shape_from_world = object.pose.inverse();
    // int loops: a key component of 65535 would make a uint16 loop `<= max` run forever.
    for (int x = min_key[0]; x <= max_key[0]; ++x) {
      for (int y = min_key[1]; y <= max_key[1]; ++y) {
        for (int z = min_key[2]; z <= max_key[2]; ++z) {
          const octomap::OcTreeKey key(static_cast<octomap::key_type>(x),
                                       static_cast<octomap::key_type>(y),
                                       static_cast<octomap::key_type>(z));
          const octomap::point3d centre = tree->keyToCoord(key);
          if (Contains(object.shape, shape_from_world,
                       Eigen::Vector3d(centre.x(), centre.y(), centre.z()))) {
            tree->updateNode(key, tree->getClampingThresMaxLog(), true);
          }
        }
      }
    }
  }
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

std::size_t CountOccupiedCells(const octomap::OcTree& tree) {
  std::size_t count = 0;
  const unsigned max_depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) count += std::size_t{1} << (3 * (max_depth - it.getDepth()));
  }
  return count;
}

}  // namespace sortie::world
