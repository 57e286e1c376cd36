#include "hw/sim/sim_hardware.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/hw/sim/sim_hardware_test_world.h"

namespace sortie::hw::sim {
namespace {

using testing::GraspPose;
using testing::HoldAt;
using testing::kPackageMarker;
using testing::kReachJoints;
using testing::TestWorld;
using testing::ViewingPose;

SimHardwareConfig QuietConfig() {
  SimHardwareConfig config;
  config.motion_capture.dropout_start_probability = 0.0;
  return config;
}

// Held in the air with the arm under the nose, out of the camera's view.
SimHardwareConfig ViewingConfig() {
  SimHardwareConfig config = QuietConfig();
  config.initial_joints = config.arm.folded_right;
  return config;
}

// Takes off with the built-in mode and waits until hovering.
void TakeOff(SimHardware& hardware) {
  ASSERT_EQ(hardware.autopilot().EnableComputerControl(), CommandResult::kAccepted);
  ASSERT_EQ(hardware.autopilot().Takeoff(), CommandResult::kAccepted);
  for (int i = 0; i < 8000 && hardware.autopilot().State().mode != FlightMode::kHovering; ++i) {
    hardware.Step();
  }
  ASSERT_EQ(hardware.autopilot().State().mode, FlightMode::kHovering);
  hardware.Advance(1.0);
}

// Sends `command` every 10 ms for `seconds`.
void FlyRpyt(SimHardware& hardware, const controllers::RpytCommand& command, double seconds) {
  const int steps = static_cast<int>(std::lround(seconds / hardware.simulation().time_step()));
  for (int i = 0; i < steps; ++i) {
    if (i % 10 == 0) {
      ASSERT_EQ(hardware.autopilot().CommandRpyt(command), CommandResult::kAccepted);
    }
    hardware.Step();
  }
}

TEST(SimAutopilotTest, TakeOffClimbsToTheTakeOffHeightAndHovers) {
  SimHardware hardware(TestWorld(), 1, QuietConfig());
  EXPECT_EQ(hardware.autopilot().State().mode, FlightMode::kLanded);
  TakeOff(hardware);
  const AutopilotState state = hardware.autopilot().State();
  EXPECT_NEAR(state.vehicle.position.z(), 0.155 + 1.0, 0.05);
  EXPECT_LT(state.vehicle.velocity.norm(), 0.1);
  EXPECT_LT(state.battery_percent, 100.0);
}

TEST(SimAutopilotTest, HoversAtTheThrustCommandTheThrustGainPredicts) {
  SimHardware hardware(TestWorld(), 2, QuietConfig());
  TakeOff(hardware);
  SimAutopilot& autopilot = hardware.sim_autopilot();
  const double k_t = autopilot.TrueThrustGain();
  EXPECT_NEAR(k_t,
              autopilot.thrust_model().ForcePerUnit(autopilot.battery().percent()) /
                  hardware.simulation().RobotMass(),
              1e-12);
  controllers::RpytCommand hover;
  hover.thrust = controllers::kGravity / k_t;  // (6.7) with R = I, a = 0
  FlyRpyt(hardware, hover, 0.5);
  const double z0 = hardware.autopilot().State().vehicle.position.z();
  const double vz0 = hardware.autopilot().State().vehicle.velocity.z();
  FlyRpyt(hardware, hover, 2.0);
  const AutopilotState state = hardware.autopilot().State();
  EXPECT_EQ(state.mode, FlightMode::kRpyt);
  EXPECT_NEAR(state.vehicle.velocity.z() - vz0, 0.0, 0.05);
  EXPECT_NEAR(state.vehicle.position.z(), z0 + 2.0 * vz0, 0.05);
  // A thrust 10 % above climbs.
  controllers::RpytCommand more = hover;
  more.thrust *= 1.1;
  FlyRpyt(hardware, more, 1.0);
  EXPECT_GT(hardware.autopilot().State().vehicle.velocity.z(), 0.5);
}

TEST(SimAutopilotTest, CommandedTiltProducesTheAccelerationOfEquation62) {
  SimHardware hardware(TestWorld(), 3, QuietConfig());
  TakeOff(hardware);
  const double pitch = 0.15;
  const double k_t = hardware.sim_autopilot().TrueThrustGain();
  controllers::RpytCommand tilt;
  tilt.pitch = pitch;
  tilt.thrust = controllers::kGravity / (k_t * std::cos(pitch));
  FlyRpyt(hardware, tilt, 0.6);  // the attitude loop settles in ~0.3 s
  Eigen::Vector3d measured = Eigen::Vector3d::Zero(), predicted = Eigen::Vector3d::Zero();
  const int samples = 400;
  for (int i = 0; i < samples; ++i) {
    FlyRpyt(hardware, tilt, 0.001);
    measured += hardware.simulation().QuadrotorAcceleration();
    const Eigen::Matrix3d rotation = hardware.simulation().QuadrotorState().pose.linear();
    predicted +=
        k_t * rotation * Eigen::Vector3d::UnitZ() * hardware.sim_autopilot().applied_thrust() +
        controllers::kGravityVector;  // (6.2) / (6.7)
  }
  measured /= samples;
  predicted /= samples;
  EXPECT_NEAR(hardware.autopilot().State().vehicle.pitch(), pitch, 0.02);
  EXPECT_NEAR(measured.x(), controllers::kGravity * std::tan(pitch), 0.15);
  EXPECT_LT((measured - predicted).norm(), 0.1);
  // The IMU reports the same acceleration in the body frame.
  const AutopilotState state = hardware.autopilot().State();
  EXPECT_NEAR(
      state.body_acceleration.z(),
      0.0 + (controllers::RotationFromEuler(state.vehicle.euler_angles).transpose() * measured).z(),
      0.3);
}

TEST(SimAutopilotTest, CommandsActAfterTheLinkLatency) {
  SimHardware hardware(TestWorld(), 4, QuietConfig());
  TakeOff(hardware);
  controllers::RpytCommand command;
  command.thrust = 40.0;
  FlyRpyt(hardware, command, 0.1);
  command.thrust = 60.0;
  ASSERT_EQ(hardware.autopilot().CommandRpyt(command), CommandResult::kAccepted);
  const double sent = hardware.time();
  while (hardware.sim_autopilot().applied_thrust() != 60.0 && hardware.time() < sent + 1.0) {
    hardware.Step();
  }
  EXPECT_NEAR(hardware.time() - sent, hardware.sim_autopilot().config().command_latency_s, 1.5e-3);
}

TEST(SimAutopilotTest, RejectsCommandsWithoutComputerControlOrWhileLanded) {
  SimHardware hardware(TestWorld(), 5, QuietConfig());
  Autopilot& autopilot = hardware.autopilot();
  EXPECT_EQ(autopilot.Takeoff(), CommandResult::kRejectedNoComputerControl);
  autopilot.EnableComputerControl();
  EXPECT_EQ(autopilot.CommandRpyt({}), CommandResult::kRejectedWrongMode);
  controllers::RpytCommand bad;
  bad.thrust = std::nan("");
  EXPECT_EQ(autopilot.CommandRpyt(bad), CommandResult::kRejectedInvalid);
  EXPECT_EQ(autopilot.Land(), CommandResult::kRejectedWrongMode);
}

TEST(SimAutopilotTest, FallsBackToHoverWhenRpytStopsAndWhenControlIsTakenAway) {
  SimHardware hardware(TestWorld(), 6, QuietConfig());
  TakeOff(hardware);
  controllers::RpytCommand hover;
  hover.thrust = controllers::kGravity / hardware.sim_autopilot().TrueThrustGain();
  FlyRpyt(hardware, hover, 0.2);
  EXPECT_EQ(hardware.autopilot().State().mode, FlightMode::kRpyt);
  hardware.Advance(0.6);  // > command_timeout_s
  EXPECT_EQ(hardware.autopilot().State().mode, FlightMode::kHovering);
  FlyRpyt(hardware, hover, 0.2);
  hardware.autopilot().DisableComputerControl();
  hardware.Step();
  EXPECT_EQ(hardware.autopilot().State().mode, FlightMode::kHovering);
  EXPECT_EQ(hardware.autopilot().CommandRpyt(hover), CommandResult::kRejectedNoComputerControl);
}

TEST(SimAutopilotTest, PositionGoalAndLandingUseTheBuiltInModes) {
  SimHardware hardware(TestWorld(), 7, QuietConfig());
  TakeOff(hardware);
  PositionYawGoal goal;
  goal.position = Eigen::Vector3d(-0.5, 0.5, 1.3);
  goal.yaw = 0.5;
  ASSERT_EQ(hardware.autopilot().CommandPositionYaw(goal), CommandResult::kAccepted);
  hardware.Advance(6.0);
  AutopilotState state = hardware.autopilot().State();
  EXPECT_LT((state.vehicle.position - goal.position).norm(), 0.03);
  EXPECT_NEAR(state.vehicle.yaw(), 0.5, 0.05);
  ASSERT_EQ(hardware.autopilot().Land(), CommandResult::kAccepted);
  hardware.Advance(8.0);
  state = hardware.autopilot().State();
  EXPECT_EQ(state.mode, FlightMode::kLanded);
  EXPECT_NEAR(state.vehicle.position.z(), 0.15, 0.03);
  EXPECT_FALSE(hardware.simulation().Crash().crashed);
}

TEST(SimArmTest, FoldMovesTheJointsAtTheSpeedLimit) {
  SimHardware hardware(TestWorld(), 8, ViewingConfig());
  HoldAt(hardware, ViewingPose(), 0.2);
  Arm& arm = hardware.arm();
  const JointVector start = arm.State().angles;
  ASSERT_EQ(arm.Fold(ArmFoldPose::kExtended), CommandResult::kAccepted);
  double max_rate = 0.0;
  for (int i = 0; i < 4000 && !arm.State().at_target; ++i) {
    HoldAt(hardware, ViewingPose(), 0.001);
    max_rate = std::max(max_rate, arm.State().rates.cwiseAbs().maxCoeff());
  }
  EXPECT_TRUE(arm.State().at_target);
  EXPECT_LT((arm.State().angles - arm.FoldPoseAngles(ArmFoldPose::kExtended)).norm(), 0.03);
  EXPECT_LT(max_rate, 0.7 + 0.05);
  EXPECT_GT(max_rate, 0.6);
  EXPECT_GT((arm.State().angles - start).norm(), 0.9);
  arm.SetPower(false);
  EXPECT_EQ(arm.CommandJointVelocities(JointVector(0.1, 0.1)), CommandResult::kRejectedNotPowered);
}

TEST(SimGripperTest, AttachesWithinToleranceAndReportsContact) {
  SimHardwareConfig config = QuietConfig();
  config.initial_joints = kReachJoints;
  config.arm.extended = kReachJoints;
  const world::WorldDescription world = TestWorld();
  SimHardware hardware(world, 9, config);
  hardware.arm().Fold(ArmFoldPose::kExtended);
  HoldAt(hardware, GraspPose(world), 0.2);
  EXPECT_FALSE(hardware.gripper().State().contact);
  hardware.gripper().Grip();
  HoldAt(hardware, GraspPose(world), 0.1);
  EXPECT_TRUE(hardware.gripper().State().contact);
  EXPECT_TRUE(hardware.simulation().Gripper().attached_package.has_value());
  hardware.gripper().Release();
  HoldAt(hardware, GraspPose(world), 0.1);
  EXPECT_FALSE(hardware.gripper().State().contact);
}

TEST(SimMotionCaptureTest, DeliversAtOneHundredHertzWithTheTrueBodyPose) {
  SimHardware hardware(TestWorld(), 10, QuietConfig());
  hardware.Advance(1.0);
  const std::optional<PoseMeasurement> sample = hardware.motion_capture().Latest();
  ASSERT_TRUE(sample.has_value());
  EXPECT_NEAR(static_cast<double>(sample->sequence), 100.0, 1.0);
  EXPECT_LT((sample->pose.translation() - hardware.simulation().QuadrotorState().pose.translation())
                .norm(),
            0.01);
  EXPECT_EQ(hardware.motion_capture().Status().health, DriverHealth::kOk);
}

TEST(SimTrackerTest, SeesThePackageMarkerInTheCameraFrame) {
  SimHardware hardware(TestWorld(), 11, ViewingConfig());
  hardware.arm().Fold(ArmFoldPose::kFoldedRight);
  HoldAt(hardware, ViewingPose(), 0.5);
  const TrackerOutput output = hardware.tracker().Output();
  EXPECT_TRUE(output.healthy);
  const TrackedMarker* marker = output.Find(kPackageMarker);
  ASSERT_NE(marker, nullptr);
  EXPECT_LT(marker->age_s, 1.0 / 30.0 + 1e-6);
  const Eigen::Isometry3d truth = (ViewingPose() * hardware.tracker().CameraInBody()).inverse() *
                                  *hardware.simulation().MarkerPose(kPackageMarker);
  EXPECT_LT((marker->pose_in_camera.translation() - truth.translation()).norm(), 0.03);
  EXPECT_GT(marker->pose_in_camera.translation().z(), 1.0);  // in front of the camera
}

TEST(SimTrackerTest, TheGripperHidesTheMarkerWhenItReachesThePlate) {
  // The plate and the marker share the package's front face: at the grasp pose the gripper sits
  // between camera and marker (the thesis's "the arm could block the marker").
  SimHardwareConfig config = QuietConfig();
  config.initial_joints = kReachJoints;
  config.arm.extended = kReachJoints;
  const world::WorldDescription world = TestWorld();
  SimHardware hardware(world, 12, config);
  hardware.arm().Fold(ArmFoldPose::kExtended);
  const Eigen::Isometry3d grasp = GraspPose(world);
  Eigen::Isometry3d back_off = grasp;
  back_off.translation().x() -= 0.4;
  HoldAt(hardware, back_off, 0.3);
  ASSERT_TRUE(hardware.tracker().Output().Has(kPackageMarker));
  HoldAt(hardware, grasp, 1.2);
  EXPECT_FALSE(hardware.tracker().Output().Has(kPackageMarker));
  EXPECT_TRUE(hardware.tracker().Output().healthy);
}

TEST(SimHardwareTest, SameSeedGivesTheSameStateHashAndAnotherSeedDoesNot) {
  auto run = [](std::uint64_t seed) {
    SimHardware hardware(
        TestWorld(), seed, SimHardwareConfig{},
        LoadFaultScenario(std::string(SORTIE_SOURCE_DIR) + "/missions/faults/wind_gusts.toml"));
    hardware.autopilot().EnableComputerControl();
    hardware.autopilot().Takeoff();
    hardware.Advance(3.0);
    return hardware.StateHash();
  };
  EXPECT_EQ(run(42), run(42));
  EXPECT_NE(run(42), run(43));
}

TEST(SimHardwareTest, RefusesAFaultTheWorldCannotProduce) {
  const FaultScenario scenario =
      ParseFaultScenario("[faults.marker_occlusion]\nmarker_id = 99\n", "occlude.toml");
  try {
    SimHardware hardware(TestWorld(), 1, SimHardwareConfig{}, scenario);
    FAIL() << "expected a refusal";
  } catch (const FaultScenarioError& error) {
    EXPECT_EQ(error.file(), "occlude.toml");
    EXPECT_EQ(error.key(), "faults.marker_occlusion.marker_id");
    EXPECT_EQ(error.line(), 1);
  }
  world::WorldDescription empty = TestWorld();
  empty.packages.clear();
  EXPECT_THROW(CheckFaultsProducible(
                   ParseFaultScenario("[faults.gripper_fails_to_hold]\n", "hold.toml"), empty),
               FaultScenarioError);
}

}  // namespace
}  // namespace sortie::hw::sim
