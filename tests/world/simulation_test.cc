#include "world/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/world/world_test_helpers.h"
#include "world/collision_world.h"

namespace sortie::world {
namespace {

using testing::EmptyWorld;
using testing::HoldController;
using testing::IdealWarehouse;
using testing::WorldsDir;

constexpr double kHalfPi = std::numbers::pi / 2.0;

TEST(SimulationTest, FreeFallMatchesGravity) {
  WorldDescription world = EmptyWorld();
  world.start_pose = MakePose({0.0, 0.0, 2.5});
  Simulation sim(world, {}, kHalfPi, 0.0);
  sim.Advance(0.5);
  const BodyState state = sim.QuadrotorState();
  const double t = sim.time();
  EXPECT_DOUBLE_EQ(t, 0.5);
  // Semi-implicit Euler: z = z0 - g dt^2 n (n + 1) / 2 exactly; within 3 mm of 1/2 g t^2.
  EXPECT_NEAR(state.pose.translation().z(), 2.5 - 0.5 * 9.81 * t * t, 3e-3);
  EXPECT_NEAR(state.linear_velocity.z(), -9.81 * t, 1e-9);
  EXPECT_NEAR(sim.QuadrotorAcceleration().z(), -9.81, 1e-9);
  EXPECT_NEAR(state.pose.translation().x(), 0.0, 1e-9);
}

TEST(SimulationTest, ThrustEqualToWeightHovers) {
  WorldDescription world = EmptyWorld();
  world.start_pose = MakePose({0.0, 0.0, 1.5});
  // Arm straight down; its weight then acts 0.12 m ahead of the centre of mass, which the torque
  // cancels exactly, so the body neither climbs, sinks nor tilts.
  Simulation sim(world, {}, kHalfPi, 0.0);
  const RobotDescription& robot = world.robot;
  const double arm_mass = robot.upper_arm_mass + robot.forearm_mass + robot.gripper_mass;
  const double pitch_torque = -arm_mass * 9.81 * robot.shoulder_in_body.x();
  sim.SetRotorWrench(sim.RobotMass() * 9.81, {0.0, pitch_torque, 0.0});
  sim.Advance(2.0);
  const BodyState state = sim.QuadrotorState();
  EXPECT_NEAR(state.pose.translation().z(), 1.5, 2e-3);
  EXPECT_NEAR(state.linear_velocity.norm(), 0.0, 2e-3);
  EXPECT_NEAR(Eigen::AngleAxisd(state.pose.linear()).angle(), 0.0, 5e-3);
  EXPECT_FALSE(sim.Crash().crashed);
}

TEST(SimulationTest, LandedRobotRestsOnTheFloorWithoutCrashing) {
  WorldDescription world = EmptyWorld();
  Simulation sim(world, {}, 0.0, 0.0);
  sim.Advance(1.0);
  EXPECT_NEAR(sim.QuadrotorState().pose.translation().z(), world.robot.body_half_extents.z(), 5e-3);
  EXPECT_FALSE(sim.Crash().crashed);
}

TEST(SimulationTest, FallingOntoTheFloorFromTwoMetresIsACrash) {
  WorldDescription world = EmptyWorld();
  world.start_pose = MakePose({0.0, 0.0, 2.0});
  Simulation sim(world, {}, 0.0, 0.0);
  sim.Advance(1.0);
  const CrashInfo crash = sim.Crash();
  ASSERT_TRUE(crash.crashed);
  EXPECT_EQ(crash.other, BodyKind::kStatic);
  // Fell 2 - 0.15 m: t = sqrt(2 h / g) = 0.614 s, v = 6.0 m/s.
  EXPECT_NEAR(crash.time, 0.614, 0.01);
  EXPECT_GT(crash.speed, 5.0);
}

TEST(SimulationTest, ArmJointFollowsPositiveRateCommandAtTheSpeedLimit) {
  WorldDescription world = EmptyWorld();
  world.start_pose = MakePose({0.0, 0.0, 1.5});
  Simulation sim(world, {}, 0.0, 0.0);
  HoldController hold;
  sim.SetJointTargets(1.0, -0.5);
  hold.Hold(sim, {0.0, 0.0, 1.5}, 0.5);
  ArmState arm = sim.JointState();
  EXPECT_NEAR(arm.shoulder, 0.35, 0.02);  // 0.7 rad/s for 0.5 s
  EXPECT_NEAR(arm.elbow, -0.35, 0.02);
  EXPECT_NEAR(arm.shoulder_rate, 0.7, 0.02);
  EXPECT_NEAR(arm.elbow_rate, -0.7, 0.02);
  hold.Hold(sim, {0.0, 0.0, 1.5}, 2.0);
  arm = sim.JointState();
  EXPECT_NEAR(arm.shoulder, 1.0, 0.01);
  EXPECT_NEAR(arm.elbow, -0.5, 0.01);
  // The forward kinematics of robot_model.h agree with the simulated gripper.
  const ArmPoint expected = EndEffectorInWorld(world.robot, sim.Configuration());
  EXPECT_NEAR((sim.EndEffectorPose().translation() - expected.position).norm(), 0.0, 2e-3);
  EXPECT_NEAR(sim.EndEffectorPose().linear().col(2).dot(expected.direction), 1.0, 1e-4);
}

// Places the robot hovering with the arm stretched forward and the gripper face `gap` in front of
// package_1's plate, shifted sideways (in the plate plane) by `lateral`.
struct GripFixture {
  WorldDescription world = IdealWarehouse();
  Eigen::Vector3d BodyPositionFacingPlate(int package, double gap, double lateral) const {
    const Package& p = world.packages[static_cast<std::size_t>(package)];
    const Eigen::Isometry3d plate = p.pose * p.plate_in_package;
    const ArmPoint effector = EndEffectorInBody(world.robot, 0.0, 0.0);
    return plate.translation() + plate.linear().col(2) * gap + Eigen::Vector3d(0.0, lateral, 0.0) -
           effector.position;
  }
};

TEST(SimulationTest, PackageGrippedWithinToleranceIsCarriedAndComesToRestInItsSlot) {
  GripFixture fixture;
  const Eigen::Vector3d grasp = fixture.BodyPositionFacingPlate(0, 0.01, 0.01);
  fixture.world.start_pose = MakePose(grasp);
  Simulation sim(fixture.world, {}, 0.0, 0.0);
  HoldController hold;
  hold.Hold(sim, grasp, 0.5);
  EXPECT_FALSE(sim.Gripper().attached_package.has_value());
  EXPECT_TRUE(sim.WithinAttachTolerance(0));
  sim.SetGripperEngaged(true);
  sim.Step();
  ASSERT_EQ(sim.Gripper().attached_package, std::optional<int>(0));
  EXPECT_TRUE(sim.Gripper().switch_pressed);

  // Lift, fly to the shelf's low-left slot (id 1) and release 2 cm above its surface.
  const Eigen::Vector3d lift = grasp + Eigen::Vector3d(-0.1, 0.0, 0.2);
  hold.FlyTo(sim, lift, 0.5, 1.0);
  const Eigen::Vector3d package_lifted = sim.PackageState(0).pose.translation();

  EXPECT_NEAR(package_lifted.z(), 0.81 + 0.2, 0.02) << "carried, not left on the table";

  const Slot& slot = *fixture.world.FindSlot(1);
  const Eigen::Vector3d package_offset = package_lifted - sim.QuadrotorState().pose.translation();
  const Eigen::Vector3d above_slot =
      slot.pose.translation() + Eigen::Vector3d(0.0, 0.0, 0.06 + 0.03) - package_offset;
  const Eigen::Vector3d approach = above_slot + Eigen::Vector3d(0.0, 0.0, 0.07);
  hold.FlyTo(sim, {lift.x(), approach.y(), lift.z()}, 0.5, 0.5);
  hold.FlyTo(sim, {lift.x(), approach.y(), approach.z()}, 0.5, 0.5);
  hold.FlyTo(sim, approach, 0.4, 0.5);
  hold.FlyTo(sim, above_slot, 0.2, 1.0);
  EXPECT_FALSE(sim.Crash().crashed);
  sim.SetGripperEngaged(false);
  EXPECT_FALSE(sim.Gripper().attached_package.has_value());
  // Back off and let the package settle.
  hold.FlyTo(sim, above_slot - Eigen::Vector3d(0.3, 0.0, 0.0), 0.3, 2.0);
  const BodyState package = sim.PackageState(0);
  EXPECT_EQ(sim.PackageSlot(0), std::optional<int>(1));
  EXPECT_NEAR(package.pose.translation().z(), slot.pose.translation().z() + 0.06, 5e-3);
  EXPECT_LT(package.linear_velocity.norm(), 1e-2);
  EXPECT_FALSE(sim.Crash().crashed);
}

TEST(SimulationTest, PackagesRestingOnTheTableFallAsleepWhereTheyStand) {
  const WorldDescription world = IdealWarehouse();
  Simulation sim(world, {}, 0.0, 0.0);
  sim.Advance(0.5);
  EXPECT_FALSE(sim.PackageSleeping(0));
  sim.Advance(2.5);
  for (int i = 0; i < sim.package_count(); ++i) {
    EXPECT_TRUE(sim.PackageSleeping(i)) << i;
    EXPECT_NEAR((sim.PackageState(i).pose.translation() -
                 world.packages[static_cast<std::size_t>(i)].pose.translation())
                    .norm(),
                0.0, 2e-3)
        << i;
  }
  EXPECT_FALSE(sim.Crash().crashed);
}

TEST(SimulationTest, PackageApproachedFourCentimetresOffIsNotAttached) {
  GripFixture fixture;
  const Eigen::Vector3d grasp = fixture.BodyPositionFacingPlate(0, 0.01, 0.04);
  fixture.world.start_pose = MakePose(grasp);
  Simulation sim(fixture.world, {}, 0.0, 0.0);
  HoldController hold;
  sim.SetGripperEngaged(true);
  hold.Hold(sim, grasp, 1.0);
  EXPECT_FALSE(sim.WithinAttachTolerance(0));
  EXPECT_FALSE(sim.Gripper().attached_package.has_value());
  EXPECT_FALSE(sim.Gripper().switch_pressed);
}

TEST(SimulationTest, TwoRunsWithTheSameInputsGiveIdenticalStateHashes) {
  const WorldDescription world = IdealWarehouse();
  auto run = [&world](double thrust_offset) {
    Simulation sim(world, {}, 0.0, 0.0);
    HoldController hold;
    sim.SetJointTargets(0.5, -0.3);
    hold.FlyTo(sim, {-1.0, 0.0, 1.0 + thrust_offset}, 0.8, 0.3);
    hold.FlyTo(sim, {0.0, -1.0, 1.2}, 0.8, 0.3);
    sim.SetPackagePose(2, MakePose({1.3, -1.0, 1.0}));  // drops onto the table
    sim.Advance(0.5);
    return sim.StateHash();
  };
  const std::uint64_t first = run(0.0);
  EXPECT_EQ(first, run(0.0));
  EXPECT_NE(first, run(1e-6));
}

// The step flushes subnormal numbers inside Bullet only (docs/performance.md): a robot hovering
// level at rest stays in the air, and the caller's floating-point mode is back after the step.
TEST(SimulationTest, AStepAtRestHoversAndLeavesTheCallersSubnormalNumbersAlone) {
  WorldDescription world = EmptyWorld();
  world.start_pose = MakePose({0.0, 0.0, 1.5});
  Simulation sim(world, {}, 0.0, 0.0);
  HoldController hold;
  hold.Hold(sim, {0.0, 0.0, 1.5}, 2.0);
  EXPECT_NEAR(sim.QuadrotorState().pose.translation().z(), 1.5, 0.05);
  volatile double tiny = 1e-310;  // subnormal
  volatile double half = tiny * 0.5;
  EXPECT_GT(half, 0.0) << "flush-to-zero leaked out of Simulation::Step";
  EXPECT_LT(half, 1e-310);
}

TEST(SimulationTest, RayCastSeesThePackageMarkerAndTheArmHidesIt) {
  GripFixture fixture;
  const Eigen::Vector3d grasp = fixture.BodyPositionFacingPlate(0, 0.3, 0.0);
  fixture.world.start_pose = MakePose(grasp);
  Simulation sim(fixture.world, {}, kHalfPi, 0.0);
  const Eigen::Vector3d marker = sim.MarkerPose(1)->translation();
  const Eigen::Vector3d camera = sim.QuadrotorState().pose * Eigen::Vector3d(0.15, 0.0, 0.05);
  EXPECT_TRUE(sim.LineOfSight(camera, marker));
  const RayHit hit = sim.RayCast(camera, marker + (marker - camera).normalized() * 0.05);
  EXPECT_EQ(hit.kind, BodyKind::kPackage);
  EXPECT_EQ(hit.index, 0);

  // A ray straight past the forearm: put the arm between camera and marker.
  Simulation blocked(fixture.world, {}, 0.0, 0.0);
  const Eigen::Isometry3d effector = blocked.EndEffectorPose();
  const Eigen::Vector3d behind_arm = effector.translation() + Eigen::Vector3d(0.0, 0.0, -0.3);
  const Eigen::Vector3d above_arm = effector.translation() + Eigen::Vector3d(-0.1, 0.0, 0.3);
  EXPECT_FALSE(blocked.LineOfSight(above_arm, behind_arm));
  const RayHit arm_hit = blocked.RayCast(above_arm, behind_arm);
  EXPECT_TRUE(arm_hit.kind == BodyKind::kForearm || arm_hit.kind == BodyKind::kUpperArm);
}

TEST(SimulationTest, SimulationAgreesWithCollisionWorldAboutTheRobotGeometry) {
  GripFixture fixture;
  Simulation sim(fixture.world, {}, 0.4, 0.2);
  CollisionWorld collision(fixture.world);
  // The gripper's face point from the simulation lies on the collision world's gripper cylinder.
  const std::array<Eigen::Isometry3d, kRobotPartCount> parts =
      RobotPartPoses(fixture.world.robot, sim.Configuration());
  const Eigen::Isometry3d gripper = parts[static_cast<std::size_t>(RobotPart::kGripper)];
  const Eigen::Vector3d local = gripper.inverse() * sim.EndEffectorPose().translation();
  EXPECT_NEAR(local.z(), 0.5 * fixture.world.robot.gripper_length, 1e-3);
  EXPECT_NEAR(local.head<2>().norm(), 0.0, 1e-3);
}

}  // namespace
}  // namespace sortie::world
