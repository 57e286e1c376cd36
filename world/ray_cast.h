// The camera's line of sight along a segment, decided analytically (issue 22): what Bullet's ray
// test from the camera to a marker (world::Simulation::LineOfSight) decides, without the ray. A
// frame of the simulated camera (hw/sim/sim_tracker.cc) casts one ray per marker in view; the
// ray test (the broadphase tree walk, the OctoMap compound's tree, a convex cast per candidate)
// was the largest ray cost of a trial (docs/performance.md, "Third session").
//
// The line of sight is blocked when the first surface on the segment lies farther than a
// tolerance from the target (the marker sits on its package's surface). That is decided per
// solid, by the interval the line spends inside it (the slab method for boxes in any
// orientation, the quadratic for cylinders and capsules). Against an axis-aligned box (the
// static world's boxes, the OctoMap's cells, an upright package; Bullet keeps boxes sharp) the
// solid is shrunk and grown by kSightBand: a segment through the shrunk box before the tolerance
// is blocked for certain, one that misses the grown box is not blocked by it. Where Bullet's
// convex cast is not exact (curved shapes: the arm's capsules, the gripper's disc, cylinders;
// boxes that are not axis-aligned) a segment near the solid is unsure. So is a graze within the
// band, an end within it, and a segment starting inside or on a solid (whose convex cast Bullet
// skips): the caller casts the ray. A solid far from the segment is never looked at: the
// static ones are found by a walk over a ground grid.
//
// World frame z up, metres. Deterministic: pure functions of the shapes and the query.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "world/geometry.h"
#include "world/surface_height.h"

namespace sortie::world {

// The solid's certain/uncertain band: Bullet's convex cast stops within 6.5e-7 m of a box face
// (tests/world/surface_height_test.cc) and within 1.5e-8 m of a curved surface (it iterates to
// a squared distance of DBL_EPSILON); 1e-5 m leaves an order of magnitude on either.
constexpr double kSightBand = 1e-5;  // m
// Where Bullet's convex cast is not exact, the decision near the solid is unsure. Against curved
// shapes (capsules, spheres, cylinders) the cast stops short of or past the surface (an arm
// capsule of 12 mm radius was reported hit 26 mm deep) or misses a segment through it: within
// kCurvedBand of one. Beside a tilted box's edge it reports hits off the surface, up to 7.6 cm
// away (SurfaceHeightTest): within kRoughBand of a box that is not axis-aligned.
constexpr double kCurvedBand = 0.005;  // m
constexpr double kRoughBand = 0.08;    // m

// Where the line a + s d (d a unit vector, s in m) runs inside a solid: s from enter to exit.
struct LineSpan {
  double enter = 0.0, exit = 0.0;  // m along d
};

// The line inside the box of half extents `half` (m) whose frame is `pose` (world).
std::optional<LineSpan> BoxLineSpan(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half,
                                    const Eigen::Vector3d& a, const Eigen::Vector3d& d);
// Inside the cylinder of `radius` about its frame's z axis, z within +-half_length.
std::optional<LineSpan> CylinderLineSpan(const Eigen::Isometry3d& pose, double radius,
                                         double half_length, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& d);
// Inside the capsule of `radius` about its frame's z axis between z = +-half_length (a sphere
// when half_length is 0).
std::optional<LineSpan> CapsuleLineSpan(const Eigen::Isometry3d& pose, double radius,
                                        double half_length, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& d);

enum class Sight { kClear, kBlocked, kUnsure };

// Folds solids into the decision for the segment from -> target with `tolerance` (m): blocked
// when a solid is entered before the point `tolerance` short of the target.
class SightTest {
 public:
  SightTest(const Eigen::Vector3d& from, const Eigen::Vector3d& target, double tolerance);

  void Box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half);
  // The same for a box of the world's axes (pose rotation the identity), faster.
  void AlignedBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& half);
  // Bullet's cylinder (its rim rounded by `margin`), capsule, sphere (half_length 0): unsure
  // within kCurvedBand, else not blocking.
  void Cylinder(const Eigen::Isometry3d& pose, double radius, double half_length, double margin);
  void Capsule(const Eigen::Isometry3d& pose, double radius, double half_length);
  // A world solid as world/simulation.cc gives it to Bullet (`margin`: its shape's margin).
  void Solid(const Shape& shape, const Eigen::Isometry3d& pose, double margin);
  // A shape not handled here near the segment: the decision is unsure unless blocked.
  void Unsure() { unsure_ = true; }

  Sight result() const {
    return blocked_ ? Sight::kBlocked : unsure_ ? Sight::kUnsure : Sight::kClear;
  }
  bool blocked() const { return blocked_; }

  const Eigen::Vector3d& from() const { return from_; }
  const Eigen::Vector3d& direction() const { return direction_; }  // unit
  double reach() const { return reach_; }  // m along direction() that can matter

 private:
  // Whether a solid's grown span can matter: met, not behind the start, entered by the reach.
  bool Near(const std::optional<LineSpan>& grown) const;

  Eigen::Vector3d from_;
  Eigen::Vector3d direction_;
  Eigen::Vector3d inverse_ = Eigen::Vector3d::Zero();  // 1 / direction, 0 where parallel
  bool parallel_[3] = {false, false, false};           // |direction| < 1e-12 along an axis
  double limit_ = 0.0;  // m: a hit before this blocks, one after does not
  double reach_ = 0.0;  // limit_ + the band
  bool blocked_ = false;
  bool unsure_ = false;
};

// The static world's solids (StaticSurfaces::Solid: boxes, cylinders, spheres, capsules, the
// OctoMap's cells) indexed by a uniform 3-D grid, each in every cell its bounding box grown by
// kRegistrationPad overlaps, but those covering more than kLargeCells cells (the floor, the
// walls), which every segment looks at once; a segment visits the cells it crosses (a 3-D grid
// walk), from its start.
class StaticSight {
 public:
  explicit StaticSight(std::vector<StaticSurfaces::Solid> solids, double cell = 0.5);
  static constexpr std::int64_t kMaxCells = 1 << 21;
  static constexpr std::int64_t kLargeCells = 64;
  static constexpr double kRegistrationPad = 10.0 * kSightBand;  // m

  // Folds every solid near the segment of `test` into it; stops once it is blocked.
  void Fold(SightTest& test) const;

  int solid_count() const { return static_cast<int>(solids_.size()); }

 private:
  void FoldSolid(int index, SightTest& test) const;

  std::vector<StaticSurfaces::Solid> solids_;
  std::vector<char> aligned_;  // per solid: a box of the world's axes (AlignedBox)
  std::vector<int> large_;     // solids looked at by every segment
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // m, the grid's low corner
  double cell_ = 0.5;                                 // m
  Eigen::Vector3i size_ = Eigen::Vector3i::Zero();    // cells along x, y, z
  std::vector<int> cell_start_;  // CSR: solids of cell c are entries [start[c], start[c + 1])
  std::vector<int> cell_solids_;
};

}  // namespace sortie::world
