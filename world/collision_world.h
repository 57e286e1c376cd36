// The collision world: the robot's geometry (body box, two capsule arm links, gripper cylinder,
// and a carried package) against the static environment, the packages and an optional OctoMap,
// through FCL. Used for guards such as "path clear" and for crash detection.
//
// Distances are in metres in the world frame. A signed distance is positive when the shapes are
// apart (the Euclidean gap) and negative when they overlap (minus the penetration depth).
//
// OctoMap cells: FCL 0.7's OcTree-vs-box distance is wrong (it can report distances to free or
// unknown space and unreliable values for boxes; see tests/world/collision_world_test.cc, which
// checks FCL's answer against the analytic one), so this class does not use fcl::OcTree. It walks
// the octree itself, pruning subtrees that hold no occupied cell or whose bounding box is farther
// than the best distance so far, and computes exact shape-vs-cube distances per occupied leaf.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "world/geometry.h"
#include "world/robot_model.h"
#include "world/world_file.h"

namespace octomap {
class OcTree;
}

namespace sortie::world {

enum class ObstacleKind { kNone, kStatic, kPackage, kOctomapCell };

struct DistanceResult {
  double distance = 0.0;  // signed, m; +infinity when the world is empty
  ObstacleKind obstacle_kind = ObstacleKind::kNone;
  int obstacle_index = -1;  // into StaticObjects() or packages; -1 for octree cells
  std::string obstacle_name;
  std::optional<RobotPart> robot_part;                    // empty when the query was a lone shape
  bool robot_part_is_payload = false;                     // the carried package was closest
  Eigen::Vector3d robot_point = Eigen::Vector3d::Zero();  // nearest points (when apart)
  Eigen::Vector3d obstacle_point = Eigen::Vector3d::Zero();  // world frame
};

struct QueryOptions {
  bool include_floor = true;     // the floor counts as an obstacle
  bool include_packages = true;  // packages (except the carried one) count
  bool include_octomap = true;
};

struct ClearanceResult {
  bool clear = true;                // every sample's distance > margin
  int first_colliding_sample = -1;  // first sample with distance <= margin
  DistanceResult first_collision;   // its distance query
  double minimum_distance = 0.0;    // over the checked samples, m (all when clear)
  int samples_checked = 0;
};

class CollisionWorld {
 public:
  // Takes the static objects (AllStaticObjects(), floor and walls included), packages at their
  // initial poses and the robot description from `world`; `octree` may be null.
  CollisionWorld(const WorldDescription& world, std::shared_ptr<const octomap::OcTree> octree);
  explicit CollisionWorld(const WorldDescription& world);  // loads the world's OctoMap, if any
  ~CollisionWorld();
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;

  // Movable objects follow the simulation (or the tracker): update a package's pose, and which
  // package the gripper carries (it then moves with the gripper and is part of the robot).
  void SetPackagePose(int package_index, const Eigen::Isometry3d& pose);
  // `package_in_gripper` is the package frame in the gripper (forearm end) frame, as returned by
  // Simulation::AttachedPackageInGripper().
  void SetCarriedPackage(
      std::optional<int> package_index,
      const Eigen::Isometry3d& package_in_gripper = Eigen::Isometry3d::Identity());
  void SetOctree(std::shared_ptr<const octomap::OcTree> octree);

  // Signed distance from the robot to the nearest obstacle.
  DistanceResult Distance(const RobotConfiguration& config, const QueryOptions& options = {}) const;
  // True when the robot is within `margin` of (or overlaps) an obstacle.
  bool InCollision(const RobotConfiguration& config, double margin = 0.0,
                   const QueryOptions& options = {}) const;
  // Checks samples in order and stops at the first whose distance <= margin.
  ClearanceResult Clearance(std::span<const RobotConfiguration> samples, double margin,
                            const QueryOptions& options = {}) const;
  // Crash detection: the body or arm overlaps an obstacle by more than `tolerance` (a resting
  // landing gear touches the floor at distance 0 and is not a crash). The gripper and a carried
  // package touch things by design and never crash (as in Simulation::Crash()).
  bool Crashed(const RobotConfiguration& config, double tolerance = 0.005) const;

  // A lone shape against the environment (no robot), e.g. a package at a candidate place.
  DistanceResult ShapeDistance(const Shape& shape, const Eigen::Isometry3d& pose,
                               const QueryOptions& options = {}) const;

  const std::vector<StaticObject>& StaticObjects() const;
  const RobotDescription& robot() const;
  const octomap::OcTree* octree() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Exact signed distance between two primitives (FCL for separated shapes, analytic or EPA
// penetration depth for overlapping ones). Exposed for tests and for tools.
struct ShapeDistanceResult {
  double distance = 0.0;  // signed, m
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();
};
ShapeDistanceResult SignedDistance(const Shape& a, const Eigen::Isometry3d& pose_a, const Shape& b,
                                   const Eigen::Isometry3d& pose_b);

}  // namespace sortie::world
