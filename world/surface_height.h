// The height of a point over the first surface straight below it, computed analytically (issue
// 22): what Bullet's ray test from the point straight down reports, without the ray. The ground
// effect (world/plant.h, world/simulation.cc) needs it every 1 ms step, where the ray test (the
// broadphase tree walk and a convex cast per candidate) cost about 1 us of a 7.5 us step.
//
// Exact shapes: boxes in any orientation (the static world's boxes, the OctoMap's cells, the
// packages; Bullet's boxes keep their true, sharp size) and cylinders whose axis is vertical away
// from their rim (Bullet rounds a cylinder's rim by its collision margin). Other shapes (spheres,
// capsules, tilted cylinders, a cylinder's rim band) mark the columns they cover as not exact; a
// look there, or one that starts inside a solid, is not answered and the caller casts the ray.
//
// World frame z up, metres. Deterministic: pure functions of the shapes and the query.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "world/geometry.h"

namespace octomap {
class OcTree;
}

namespace sortie::world {

// Where the vertical line through (x, y) runs inside a solid: world z from `low` to `high`.
struct VerticalSpan {
  double low = 0.0, high = 0.0;  // m
};

// The span of the vertical line through (x, y) inside the box of half extents `half` (m) whose
// frame is `pose` (world), if the line meets it (the slab method in the box's frame; a line on
// a face counts as inside).
std::optional<VerticalSpan> BoxVerticalSpan(const Eigen::Isometry3d& pose,
                                            const Eigen::Vector3d& half, double x, double y);

// The result of looking straight down from a point.
struct SurfaceLook {
  bool exact = true;  // false: a shape here is not handled exactly (cast the ray instead)
  // m from the point down to the first surface within the range; +inf when none is.
  double height = 0.0;
};

// Folds one solid's span into a look from height `from_z` over `range`: a span wholly below
// counts with its top, one the point lies inside makes the look not exact.
void FoldSpan(const VerticalSpan& span, double from_z, double range, SurfaceLook& look);

// The static world's solids indexed by a uniform grid over the ground plane.
class StaticSurfaces {
 public:
  struct Solid {
    Shape shape;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // shape frame in the world
    double margin = 0.0;  // m, Bullet's collision margin (rounds a cylinder's rim)
  };

  // `cell` m: the grid's cell edge. The grid covers the solids' bounding boxes, at most
  // kMaxCells cells (the edge grows to fit).
  explicit StaticSurfaces(std::vector<Solid> solids, double cell = 0.25);
  static constexpr std::int64_t kMaxCells = 1 << 20;

  // Every occupied leaf of the OctoMap as an axis-aligned box (as world/simulation.cc gives
  // Bullet its cells).
  static std::vector<Solid> OctomapSolids(const octomap::OcTree& octree);

  // Looking down from `from` (world) over `range` m.
  SurfaceLook Look(const Eigen::Vector3d& from, double range) const;

  int solid_count() const { return static_cast<int>(solids_.size()); }

 private:
  std::vector<Solid> solids_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();  // m, the grid's low corner
  double cell_ = 0.25;                                // m
  int columns_ = 0, rows_ = 0;
  std::vector<int> cell_start_;  // CSR: solids of cell c are entries [start[c], start[c + 1])
  std::vector<int> cell_solids_;
};

}  // namespace sortie::world
