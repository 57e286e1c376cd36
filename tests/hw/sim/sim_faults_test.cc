// Each injected fault visibly takes effect in the simulated robot, and without a scenario
// nothing is injected. One scenario file per fault, from missions/faults/.
#include <gtest/gtest.h>

#include <string>

#include "hw/sim/sim_hardware.h"
#include "tests/hw/sim/sim_hardware_test_world.h"

namespace sortie::hw::sim {
namespace {

using testing::GraspPose;
using testing::HoldAt;
using testing::kPackageMarker;
using testing::kReachJoints;
using testing::TestWorld;
using testing::ViewingPose;

FaultScenario Scenario(const std::string& name) {
  return LoadFaultScenario(std::string(SORTIE_SOURCE_DIR) + "/missions/faults/" + name + ".toml");
}

// Arm under the nose, out of the camera's view.
SimHardwareConfig ViewConfig() {
  SimHardwareConfig config;
  config.motion_capture.dropout_start_probability = 0.0;
  config.initial_joints = config.arm.folded_right;
  return config;
}

SimHardwareConfig ReachConfig() {
  SimHardwareConfig config;
  config.motion_capture.dropout_start_probability = 0.0;
  config.initial_joints = kReachJoints;
  config.arm.extended = kReachJoints;
  return config;
}

// Grasps the package at the grasp pose and lifts it 0.3 m; returns the lifted body pose.
Eigen::Isometry3d GraspAndLift(SimHardware& hardware) {
  const world::WorldDescription& world = hardware.simulation().world();
  hardware.arm().Fold(ArmFoldPose::kExtended);
  HoldAt(hardware, GraspPose(world), 0.1);
  hardware.gripper().Grip();
  HoldAt(hardware, GraspPose(world), 0.1);
  Eigen::Isometry3d lifted = GraspPose(world);
  lifted.translation().z() += 0.3;
  HoldAt(hardware, lifted, 0.1);
  return lifted;
}

double PackageHeight(const SimHardware& hardware) {
  return hardware.simulation().PackageState(0).pose.translation().z();
}

TEST(SimFaultsTest, WithInjectionOffNothingIsInjected) {
  SimHardware hardware(TestWorld(), 1, ReachConfig());
  const Eigen::Isometry3d lifted = GraspAndLift(hardware);
  HoldAt(hardware, lifted, 3.0);
  EXPECT_TRUE(hardware.simulation().Gripper().attached_package.has_value());
  EXPECT_TRUE(hardware.gripper().State().contact);
  EXPECT_EQ(hardware.motion_capture().Status().health, DriverHealth::kOk);
  EXPECT_TRUE(hardware.tracker().Output().healthy);
  EXPECT_FALSE(hardware.ControllerFault().has_value());
  EXPECT_EQ(hardware.WindForce(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(hardware.faults().Log().empty());
  EXPECT_FALSE(hardware.faults().Enabled());
}

TEST(SimFaultsTest, GripperFailsToHoldDropsThePackageInTransit) {
  SimHardware hardware(TestWorld(), 2, ReachConfig(), Scenario("gripper_fails_to_hold"));
  const Eigen::Isometry3d lifted = GraspAndLift(hardware);
  const double carried = PackageHeight(hardware);
  HoldAt(hardware, lifted, 0.5);
  EXPECT_TRUE(hardware.simulation().Gripper().attached_package.has_value());
  HoldAt(hardware, lifted, 1.0);  // delay_s = 1 after the attach
  EXPECT_FALSE(hardware.simulation().Gripper().attached_package.has_value());
  EXPECT_TRUE(hardware.gripper().State().engaged);  // the driver still thinks it grips
  EXPECT_FALSE(hardware.gripper().State().contact);
  EXPECT_LT(PackageHeight(hardware), carried - 0.1);
  ASSERT_EQ(hardware.faults().Log().size(), 1u);
  EXPECT_EQ(hardware.faults().Log()[0].kind, FaultKind::kGripperFailsToHold);
}

TEST(SimFaultsTest, MotionCaptureIsLostWhileGripping) {
  SimHardware hardware(TestWorld(), 3, ReachConfig(), Scenario("mocap_lost_while_gripping"));
  HoldAt(hardware, ViewingPose(), 0.5);
  EXPECT_EQ(hardware.motion_capture().Status().health, DriverHealth::kOk);
  const Eigen::Isometry3d lifted = GraspAndLift(hardware);
  HoldAt(hardware, lifted, 0.3);
  EXPECT_EQ(hardware.motion_capture().Status().health, DriverHealth::kNotResponding);
  HoldAt(hardware, lifted, 2.0);  // duration_s = 2
  EXPECT_EQ(hardware.motion_capture().Status().health, DriverHealth::kOk);
}

TEST(SimFaultsTest, GripperSwitchFailsToDetectAnAttachedPlate) {
  SimHardware hardware(TestWorld(), 4, ReachConfig(), Scenario("gripper_switch_fails_to_detect"));
  const Eigen::Isometry3d lifted = GraspAndLift(hardware);
  HoldAt(hardware, lifted, 0.2);
  EXPECT_TRUE(hardware.simulation().Gripper().switch_pressed);
  EXPECT_FALSE(hardware.gripper().State().contact);
}

TEST(SimFaultsTest, ObjectIsMisplacedWhenReleased) {
  auto place = [](SimHardware& hardware) {
    const Eigen::Isometry3d lifted = GraspAndLift(hardware);
    HoldAt(hardware, lifted, 0.2);
    hardware.gripper().Release();
    HoldAt(hardware, lifted, 1.0);
    const world::BodyState package = hardware.simulation().PackageState(0);
    return Eigen::Vector3d(package.pose.translation());
  };
  SimHardware clean(TestWorld(), 5, ReachConfig());
  SimHardware faulty(TestWorld(), 5, ReachConfig(), Scenario("object_misplaced_on_shelf"));
  const Eigen::Vector3d where = place(clean);
  const Eigen::Vector3d misplaced = place(faulty);
  EXPECT_GT((misplaced - where).head<2>().norm(), 0.08);
  EXPECT_EQ(faulty.faults().Log().at(0).kind, FaultKind::kObjectMisplacedOnShelf);
}

TEST(SimFaultsTest, ObjectIsMovedOutOfTheWorkspace) {
  SimHardware hardware(TestWorld(), 6, ReachConfig(), Scenario("object_out_of_workspace"));
  const Eigen::Vector3d start = hardware.simulation().PackageState(0).pose.translation();
  hardware.Advance(0.9);
  EXPECT_LT((hardware.simulation().PackageState(0).pose.translation() - start).norm(), 0.01);
  hardware.Advance(0.6);
  const Eigen::Vector3d moved = hardware.simulation().PackageState(0).pose.translation();
  EXPECT_GT((moved - start).head<2>().norm(), 1.0);
  EXPECT_LT(moved.z(), 0.1);  // on the floor
}

TEST(SimFaultsTest, CameraStopsResponding) {
  SimHardware hardware(TestWorld(), 7, ViewConfig(), Scenario("camera_stops"));
  hardware.arm().Fold(ArmFoldPose::kFoldedRight);
  HoldAt(hardware, ViewingPose(), 0.9);
  EXPECT_TRUE(hardware.tracker().Output().healthy);
  EXPECT_NE(hardware.tracker().Output().Find(kPackageMarker), nullptr);
  HoldAt(hardware, ViewingPose(), 0.7);
  EXPECT_FALSE(hardware.tracker().Output().healthy);
  EXPECT_EQ(hardware.tracker().Status().health, DriverHealth::kNotResponding);
}

TEST(SimFaultsTest, MarkerOcclusionHidesMarkersInItsWindow) {
  SimHardware hardware(TestWorld(), 8, ViewConfig(), Scenario("marker_occlusion"));
  hardware.arm().Fold(ArmFoldPose::kFoldedRight);
  HoldAt(hardware, ViewingPose(), 0.9);
  EXPECT_NE(hardware.tracker().Output().Find(kPackageMarker), nullptr);
  HoldAt(hardware, ViewingPose(), 1.5);  // t = 2.4 s, unseen since 1 s
  EXPECT_TRUE(hardware.tracker().Output().healthy);
  EXPECT_EQ(hardware.tracker().Output().Find(kPackageMarker), nullptr);
  HoldAt(hardware, ViewingPose(), 1.0);  // window ended at 3 s
  EXPECT_NE(hardware.tracker().Output().Find(kPackageMarker), nullptr);
}

TEST(SimFaultsTest, TrackerConfusesMarkerIds) {
  SimHardware hardware(TestWorld(), 9, ViewConfig(), Scenario("tracker_id_confusion"));
  hardware.arm().Fold(ArmFoldPose::kFoldedRight);
  HoldAt(hardware, ViewingPose(), 1.5);
  const TrackerOutput output = hardware.tracker().Output();
  ASSERT_NE(output.Find(kPackageMarker + 1), nullptr);
  EXPECT_LT(output.Find(kPackageMarker + 1)->age_s, 0.05);
  ASSERT_NE(output.Find(kPackageMarker), nullptr);
  EXPECT_GT(output.Find(kPackageMarker)->age_s, 0.4);  // last seen correctly before 1 s
}

TEST(SimFaultsTest, BatterySagDropsTheCharge) {
  SimHardware hardware(TestWorld(), 10, ReachConfig(), Scenario("battery_sag"));
  hardware.Advance(0.99);
  const double before = hardware.autopilot().State().battery_percent;
  hardware.Advance(0.02);
  EXPECT_NEAR(hardware.autopilot().State().battery_percent, before - 30.0, 0.01);
}

TEST(SimFaultsTest, ControllerFailureRaisesTheFlagAndCorruptsCommands) {
  SimHardware hardware(TestWorld(), 11, SimHardwareConfig{}, Scenario("controller_failure"));
  hardware.autopilot().EnableComputerControl();
  hardware.autopilot().Takeoff();
  hardware.Advance(1.9);
  EXPECT_FALSE(hardware.ControllerFault().has_value());
  hardware.Advance(0.2);
  ASSERT_TRUE(hardware.ControllerFault().has_value());
  EXPECT_EQ(hardware.ControllerFault()->mode, ControllerFailureMode::kCorruptCommands);
  // Level command, biased by 0.15 rad in roll and pitch.
  for (int i = 0; i < 600; ++i) {
    controllers::RpytCommand level;
    level.thrust = controllers::kGravity / hardware.sim_autopilot().TrueThrustGain();
    if (i % 10 == 0) hardware.autopilot().CommandRpyt(level);
    hardware.Step();
  }
  EXPECT_NEAR(hardware.autopilot().State().vehicle.pitch(), 0.15, 0.03);
}

TEST(SimFaultsTest, WindGustsPushTheHoveringVehicle) {
  auto hover_error = [](SimHardware& hardware) {
    hardware.autopilot().EnableComputerControl();
    hardware.autopilot().Takeoff();
    hardware.Advance(6.0);
    return hardware.autopilot().State().vehicle.position.head<2>().norm();
  };
  SimHardware calm(TestWorld(), 12);
  SimHardware windy(TestWorld(), 12, SimHardwareConfig{}, Scenario("wind_gusts"));
  const double calm_error = hover_error(calm);
  const double windy_error = hover_error(windy);
  EXPECT_GT(windy.WindForce().x(), 0.0);
  EXPECT_GT(windy_error, calm_error + 0.02);
}

}  // namespace
}  // namespace sortie::hw::sim
