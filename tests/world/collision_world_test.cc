#include "world/collision_world.h"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/distance.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <vector>

#include "tests/world/world_test_helpers.h"
#include "world/octree_builder.h"

namespace sortie::world {
namespace {

using testing::EmptyWorld;
using testing::WorldsDir;

constexpr double kTolerance = 1e-4;  // m, GJK's accuracy on these sizes

Eigen::Isometry3d At(double x, double y, double z) { return MakePose({x, y, z}); }

TEST(SignedDistanceTest, SphereSphereApartAndOverlapping) {
  EXPECT_NEAR(
      SignedDistance(Shape::Sphere(0.2), At(0, 0, 0), Shape::Sphere(0.3), At(1, 0, 0)).distance,
      0.5, kTolerance);
  EXPECT_NEAR(
      SignedDistance(Shape::Sphere(0.2), At(0, 0, 0), Shape::Sphere(0.3), At(0.4, 0, 0)).distance,
      -0.1, kTolerance);
}

TEST(SignedDistanceTest, BoxBoxFaceAndEdge) {
  const Shape cube = Shape::Box({1, 1, 1});
  EXPECT_NEAR(SignedDistance(cube, At(0, 0, 0), cube, At(1.5, 0, 0)).distance, 0.5, kTolerance);
  EXPECT_NEAR(SignedDistance(cube, At(0, 0, 0), cube, At(1.5, 1.5, 0)).distance, std::sqrt(0.5),
              kTolerance);
  // Rotated 45 degrees about z: its edge reaches sqrt(0.5) from its centre.
  EXPECT_NEAR(
      SignedDistance(cube, At(0, 0, 0), cube, MakePose({2.0, 0, 0}, 0, 0, M_PI / 4)).distance,
      2.0 - 0.5 - std::sqrt(0.5), kTolerance);
  EXPECT_NEAR(SignedDistance(cube, At(0, 0, 0), cube, At(0.9, 0, 0)).distance, -0.1, kTolerance);
}

TEST(SignedDistanceTest, BoxSphereFaceAndEdge) {
  const Shape cube = Shape::Box({1, 1, 1});
  EXPECT_NEAR(SignedDistance(cube, At(0, 0, 0), Shape::Sphere(0.1), At(1, 0, 0)).distance, 0.4,
              kTolerance);
  EXPECT_NEAR(SignedDistance(cube, At(0, 0, 0), Shape::Sphere(0.1), At(1, 1, 0)).distance,
              std::sqrt(0.5) - 0.1, kTolerance);
  EXPECT_NEAR(SignedDistance(cube, At(0, 0, 0), Shape::Sphere(0.1), At(0.55, 0, 0)).distance, -0.05,
              kTolerance);
}

TEST(SignedDistanceTest, CapsuleAgainstBoxSphereAndCapsule) {
  const Shape capsule = Shape::Capsule(0.05, 1.0);  // along z
  EXPECT_NEAR(SignedDistance(capsule, At(1, 0, 0), Shape::Box({1, 1, 1}), At(0, 0, 0)).distance,
              0.45, kTolerance);
  // Above the box: the cap is 0.55 above the capsule's centre.
  EXPECT_NEAR(SignedDistance(capsule, At(0, 0, 1.5), Shape::Box({1, 1, 1}), At(0, 0, 0)).distance,
              1.5 - 0.5 - 0.55, kTolerance);
  EXPECT_NEAR(SignedDistance(capsule, At(0, 0, 0), Shape::Sphere(0.2), At(0, 0.5, 0.2)).distance,
              0.25, kTolerance);
  EXPECT_NEAR(SignedDistance(capsule, At(0, 0, 0), capsule, At(0.3, 0, 0.4)).distance, 0.2,
              kTolerance);
}

TEST(SignedDistanceTest, CylinderAgainstBoxSphereAndCylinder) {
  const Shape cylinder = Shape::Cylinder(0.1, 0.5);  // along z
  EXPECT_NEAR(SignedDistance(cylinder, At(1, 0, 0), Shape::Box({1, 1, 1}), At(0, 0, 0)).distance,
              0.4, kTolerance);
  EXPECT_NEAR(SignedDistance(cylinder, At(0, 0, 1), Shape::Box({1, 1, 1}), At(0, 0, 0)).distance,
              1 - 0.5 - 0.25, kTolerance);
  EXPECT_NEAR(SignedDistance(cylinder, At(0, 0, 0), Shape::Sphere(0.2), At(0.6, 0, 0)).distance,
              0.3, kTolerance);
  EXPECT_NEAR(SignedDistance(cylinder, At(0, 0, 0), cylinder, At(0.5, 0, 0)).distance, 0.3,
              kTolerance);
}

// A world with one occupied 5 cm cell, [1.0, 1.05] x [0, 0.05] x [0, 0.05], and nothing else.
std::shared_ptr<octomap::OcTree> SingleCell() {
  auto tree = std::make_shared<octomap::OcTree>(0.05);
  tree->updateNode(octomap::point3d(1.025f, 0.025f, 0.025f), true);
  tree->updateInnerOccupancy();
  return tree;
}

WorldDescription NoRoom() {
  WorldDescription world = EmptyWorld();
  world.room.walls = false;
  return world;
}

QueryOptions OctomapOnly() {
  QueryOptions options;
  options.include_floor = false;
  options.include_packages = false;
  return options;
}

TEST(CollisionWorldOctomapTest, DistanceToASingleCellMatchesTheAnalyticValue) {
  const CollisionWorld world(NoRoom(), SingleCell());
  const DistanceResult sphere =
      world.ShapeDistance(Shape::Sphere(0.1), At(0.5, 0.025, 0.025), OctomapOnly());
  EXPECT_EQ(sphere.obstacle_kind, ObstacleKind::kOctomapCell);
  EXPECT_NEAR(sphere.distance, 0.4, kTolerance);
  const DistanceResult box = world.ShapeDistance(Shape::Box({1, 1, 1}), At(0, 0, 0), OctomapOnly());
  EXPECT_NEAR(box.distance, 0.5, kTolerance);
  // Diagonal: from the cube's corner (0.5, 0.45, 0.45) to the cell's corner (1.0, 0.05, 0.05).
  const DistanceResult corner =
      world.ShapeDistance(Shape::Box({1, 1, 1}), At(0, 0.95, 0.95), OctomapOnly());
  EXPECT_NEAR(corner.distance, std::sqrt(0.25 + 0.16 + 0.16), kTolerance);
  // Overlapping the cell by 2 cm.
  const DistanceResult inside =
      world.ShapeDistance(Shape::Box({0.1, 0.1, 0.1}), At(0.97, 0.025, 0.025), OctomapOnly());
  EXPECT_NEAR(inside.distance, -0.02, kTolerance);
}

TEST(CollisionWorldOctomapTest, NearestOfManyCellsIsFound) {
  std::vector<StaticObject> objects;
  objects.push_back({"wall", Shape::Box({0.2, 2.0, 2.0}), At(2.0, 0, 1.0), 0.8});
  objects.push_back({"block", Shape::Box({0.4, 0.4, 0.4}), At(-1.0, 0.5, 1.0), 0.8});
  const std::shared_ptr<const octomap::OcTree> tree = BuildOctree(objects, 0.05);
  const CollisionWorld world(NoRoom(), tree);
  // The wall's cells span x in [1.9, 2.1] (cell centres inside the box, 5 cm cells).
  const DistanceResult wall =
      world.ShapeDistance(Shape::Sphere(0.1), At(1.5, 0, 1.0), OctomapOnly());
  EXPECT_NEAR(wall.distance, 1.9 - 1.5 - 0.1, kTolerance);
  const DistanceResult block =
      world.ShapeDistance(Shape::Sphere(0.1), At(-1.0, 0.5, 1.5), OctomapOnly());
  EXPECT_NEAR(block.distance, 1.5 - 1.2 - 0.1, kTolerance);
}

// FCL 0.7's own fcl::OcTree distance: the reason CollisionWorld does not use it (fcl issues #639,
// #640). If this starts failing because FCL got it right, the workaround may be reconsidered.
TEST(CollisionWorldOctomapTest, FclOcTreeBoxDistanceDisagreesWithTheAnalyticValue) {
  const std::shared_ptr<octomap::OcTree> tree = SingleCell();
  fcl::OcTreed fcl_tree(tree);
  fcl::Boxd box(1.0, 1.0, 1.0);
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  fcl::DistanceResultd result;
  fcl::distance(&box, Eigen::Isometry3d::Identity() * At(0, 0.95, 0.95), &fcl_tree,
                Eigen::Isometry3d::Identity(), request, result);
  const double analytic = std::sqrt(0.25 + 0.2025 + 0.2025);
  RecordProperty("fcl_octree_distance", std::to_string(result.min_distance));
  const Eigen::Vector3d gap = result.nearest_points[1] - result.nearest_points[0];
  const bool distance_wrong = std::abs(result.min_distance - analytic) > 1e-3;
  const bool points_wrong = std::abs(gap.norm() - result.min_distance) > 1e-3;
  EXPECT_TRUE(distance_wrong || points_wrong)
      << "FCL now returns " << result.min_distance << " (analytic " << analytic << ")";
}

TEST(CollisionWorldTest, RobotDistanceToAWallMatchesTheGeometry) {
  WorldDescription world = NoRoom();
  world.statics.push_back({"wall", Shape::Box({0.1, 4, 3}), At(2.0, 0, 1.5), 0.8});
  const CollisionWorld collision(world, nullptr);
  QueryOptions no_floor;
  no_floor.include_floor = false;
  RobotConfiguration config;
  config.body_pose = At(0.5, 0, 1.5);  // arm forward: gripper face at x = 0.5 + 0.71
  const DistanceResult d = collision.Distance(config, no_floor);
  EXPECT_EQ(d.obstacle_name, "wall");
  EXPECT_EQ(d.robot_part, RobotPart::kGripper);
  EXPECT_NEAR(d.distance, 1.95 - (0.5 + 0.12 + 0.30 + 0.25 + 0.04), kTolerance);
  // Arm straight down: the body's front face at x = 0.8 is nearest.
  config.shoulder = M_PI / 2;
  const DistanceResult body = collision.Distance(config, no_floor);
  EXPECT_EQ(body.robot_part, RobotPart::kBody);
  EXPECT_NEAR(body.distance, 1.95 - 0.8, kTolerance);
  EXPECT_FALSE(collision.InCollision(config, 1.1, no_floor));
  EXPECT_TRUE(collision.InCollision(config, 1.2, no_floor));
  // With the floor: the gripper's lower rim is 1.5 - 0.1 - 0.59 = 0.81 m above it.
  const DistanceResult floor = collision.Distance(config);
  EXPECT_EQ(floor.obstacle_name, "floor");
  EXPECT_NEAR(floor.distance, 0.81, kTolerance);
}

// 101 samples along x from -1.5 to 1.0 at the pillar's y (-0.2, 1.6; radius 0.15) and 1.5 m up.
std::vector<RobotConfiguration> LineAt(double y) {
  std::vector<RobotConfiguration> samples;
  for (int i = 0; i <= 100; ++i) {
    RobotConfiguration config;
    config.body_pose = At(-1.5 + 0.025 * i, y, 1.5);
    samples.push_back(config);
  }
  return samples;
}

TEST(CollisionWorldTest, TrajectoryThroughThePillarIsNotClearAndNamesTheFirstCollidingSample) {
  const CollisionWorld world(LoadWorldFile(WorldsDir() / "warehouse.toml"));
  const ClearanceResult result = world.Clearance(LineAt(1.6), 0.05);
  EXPECT_FALSE(result.clear);
  // The gripper face (0.71 m ahead of the body) comes within 5 cm of the pillar's surface
  // (x = -0.35) when the body reaches x = -1.11: sample 16 (x = -1.1) at 4 cm.
  EXPECT_EQ(result.first_colliding_sample, 16);
  EXPECT_EQ(result.samples_checked, 17);
  EXPECT_EQ(result.first_collision.obstacle_name, "pillar");
  EXPECT_EQ(result.first_collision.robot_part, RobotPart::kGripper);
  EXPECT_NEAR(result.first_collision.distance, 0.04, kTolerance);
  EXPECT_NEAR(world.Distance(LineAt(1.6)[15]).distance, 0.065, kTolerance);
}

TEST(CollisionWorldTest, TrajectoryBesideThePillarIsClear) {
  const CollisionWorld world(LoadWorldFile(WorldsDir() / "warehouse.toml"));
  const ClearanceResult result = world.Clearance(LineAt(0.5), 0.05);
  EXPECT_TRUE(result.clear);
  EXPECT_EQ(result.first_colliding_sample, -1);
  EXPECT_EQ(result.samples_checked, 101);
}

TEST(CollisionWorldTest, TrajectoryThroughAnOctomapWallIsNotClear) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "cluttered.toml");
  const CollisionWorld collision(world);
  // Along y = -1.6 at 1.2 m the wall at x = 0.5 (cells from x = 0.45) blocks the way.
  std::vector<RobotConfiguration> samples;
  for (int i = 0; i <= 100; ++i) {
    RobotConfiguration config;
    config.body_pose = At(-1.5 + 0.02 * i, -1.6, 1.2);
    samples.push_back(config);
  }
  const ClearanceResult result = collision.Clearance(samples, 0.05);
  ASSERT_FALSE(result.clear);
  EXPECT_EQ(result.first_collision.obstacle_kind, ObstacleKind::kOctomapCell);
  EXPECT_EQ(result.first_collision.robot_part, RobotPart::kGripper);
  // The gripper face (x + 0.71) within 5 cm of x = 0.45: from sample 60 (x = -0.3), 4 cm.
  EXPECT_EQ(result.first_colliding_sample, 60);
  EXPECT_NEAR(result.first_collision.distance, 0.04, kTolerance);
  // Through the doorway (y = 0) it is clear.
  for (RobotConfiguration& config : samples) config.body_pose.translation().y() = 0.0;
  EXPECT_TRUE(collision.Clearance(samples, 0.05).clear);
}

TEST(CollisionWorldTest, CrashDetectionIgnoresLandingButNotTheTable) {
  const CollisionWorld world(LoadWorldFile(WorldsDir() / "warehouse.toml"));
  RobotConfiguration landed;
  landed.body_pose = At(-1.0, 0.0, 0.15);
  EXPECT_FALSE(world.Crashed(landed));
  EXPECT_TRUE(world.InCollision(landed, 0.01));  // touching the floor
  QueryOptions no_floor;
  no_floor.include_floor = false;
  EXPECT_FALSE(world.InCollision(landed, 0.01, no_floor));
  RobotConfiguration in_table;
  in_table.body_pose = At(1.3, -1.2, 0.8);
  EXPECT_TRUE(world.Crashed(in_table));
  EXPECT_LT(world.Distance(in_table).distance, -0.05);
}

TEST(CollisionWorldTest, GripperOnAPlateIsNotACrashAndACarriedPackageMovesWithTheRobot) {
  const WorldDescription warehouse = LoadWorldFile(WorldsDir() / "warehouse.toml");
  CollisionWorld world(warehouse, nullptr);
  const Package& package = warehouse.packages[0];
  const Eigen::Vector3d plate = (package.pose * package.plate_in_package).translation();
  RobotConfiguration grasp;
  grasp.body_pose = MakePose(plate - EndEffectorInBody(warehouse.robot, 0, 0).position +
                             Eigen::Vector3d(0.003, 0, 0));  // gripper 3 mm into the plate
  EXPECT_FALSE(world.Crashed(grasp));
  EXPECT_EQ(world.Distance(grasp).obstacle_name, "package_1");

  // Carried 0.6 m higher, the package is part of the robot. The gripper frame's axes are
  // (-z, y, x) of the world here: the package's centre lies 7.5 cm along the gripper's z and 2 cm
  // above its plate (gripper -x).
  Eigen::Isometry3d in_gripper = Eigen::Isometry3d::Identity();
  in_gripper.linear() = MakePose({0, 0, 0}, 0, M_PI / 2, 0).linear().transpose();
  in_gripper.translation() = Eigen::Vector3d(-0.02, 0.0, 0.075 + 0.003);
  world.SetCarriedPackage(0, in_gripper);
  RobotConfiguration carried = grasp;
  carried.body_pose.translation().z() += 0.6;
  const DistanceResult d = world.Distance(carried);
  EXPECT_NE(d.obstacle_name, "package_1");
  EXPECT_TRUE(d.robot_part_is_payload);
  // Its bottom edge (z = 1.35) to package_2's top edge (z = 0.87, 15 cm aside).
  EXPECT_EQ(d.obstacle_name, "package_2");
  EXPECT_NEAR(d.distance, std::hypot(0.15, 1.35 - 0.87), kTolerance);
}

}  // namespace
}  // namespace sortie::world
