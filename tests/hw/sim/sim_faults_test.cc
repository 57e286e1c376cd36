// Each injected fault acts physically on the simulated plant or a sensor (never on a controller
// status or a package's pose by hand), its record says whether it took effect, and without a
// scenario nothing is injected. One scenario file per fault, from missions/faults/.
#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <utility>

#include "controllers/controller_status_monitor.h"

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
  EXPECT_EQ(hardware.WindForce(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(hardware.faults().Log().empty());
  EXPECT_FALSE(hardware.faults().Enabled());
}

// HoldAt teleports the robot to rest before every step, so each step is a free fall in which the
// magnet carries nothing; the rotors' lift (here as an external force equal to the robot's
// weight) is what loads it with the package's weight.
void Lift(SimHardware& hardware) {
  hardware.simulation().SetExternalForce(
      Eigen::Vector3d(0.0, 0.0, hardware.simulation().RobotMass() * 9.81));
}

TEST(SimFaultsTest, GripperFailsToHoldDropsThePackageInTransit) {
  SimHardware hardware(TestWorld(), 2, ReachConfig(), Scenario("gripper_fails_to_hold"));
  const Eigen::Isometry3d lifted = GraspAndLift(hardware);
  Lift(hardware);
  const double carried = PackageHeight(hardware);
  HoldAt(hardware, lifted, 0.5);
  EXPECT_TRUE(hardware.simulation().Gripper().attached_package.has_value());
  HoldAt(hardware, lifted, 1.0);  // delay_s = 1 after the attach
  EXPECT_FALSE(hardware.simulation().Gripper().attached_package.has_value());
  EXPECT_TRUE(hardware.gripper().State().engaged);  // the driver still thinks it grips
  EXPECT_FALSE(hardware.gripper().State().contact);
  EXPECT_LT(PackageHeight(hardware), carried - 0.1);
  EXPECT_EQ(hardware.simulation().Magnet().pull_offs, 1) << "came off under its own load";
  EXPECT_DOUBLE_EQ(hardware.simulation().Magnet().holding_force, 0.5);
  ASSERT_EQ(hardware.faults().Log().size(), 1u);
  EXPECT_EQ(hardware.faults().Log()[0].kind, FaultKind::kGripperFailsToHold);
  EXPECT_TRUE(hardware.faults().Log()[0].took_effect);
  // Released, the magnet is whole again.
  hardware.gripper().Release();
  HoldAt(hardware, lifted, 0.01);
  EXPECT_DOUBLE_EQ(hardware.simulation().Magnet().holding_force, 0.0);  // ideal latch again
}

// A magnet weakened to more than the package's load holds it: the fault never takes effect.
TEST(SimFaultsTest, AWeakenedMagnetThatStillHoldsIsRecordedAsWithoutEffect) {
  const FaultScenario scenario = ParseFaultScenario(
      "[faults.gripper_fails_to_hold]\ndelay_s = 0.5\nholding_force_n = 40.0\n", "strong.toml");
  SimHardware hardware(TestWorld(), 2, ReachConfig(), scenario);
  const Eigen::Isometry3d lifted = GraspAndLift(hardware);
  Lift(hardware);
  HoldAt(hardware, lifted, 1.5);
  EXPECT_GT(hardware.simulation().Magnet().demand, 1.0) << "loaded by the package";
  EXPECT_TRUE(hardware.simulation().Gripper().attached_package.has_value());
  ASSERT_EQ(hardware.faults().Log().size(), 1u);
  EXPECT_FALSE(hardware.faults().Log()[0].took_effect);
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
  EXPECT_TRUE(hardware.faults().Log().at(0).took_effect);
}

TEST(SimFaultsTest, GripperSwitchFailsToDetectAnAttachedPlate) {
  SimHardware hardware(TestWorld(), 4, ReachConfig(), Scenario("gripper_switch_fails_to_detect"));
  const Eigen::Isometry3d lifted = GraspAndLift(hardware);
  HoldAt(hardware, lifted, 0.2);
  EXPECT_TRUE(hardware.simulation().Gripper().switch_pressed);
  EXPECT_FALSE(hardware.gripper().State().contact);
  EXPECT_TRUE(hardware.faults().Log().at(0).took_effect);
}

// A switch stuck open while nothing touches it reads what it would have read anyway.
TEST(SimFaultsTest, AStuckSwitchWithNothingToDetectNeverTakesEffect) {
  SimHardware hardware(TestWorld(), 4, ReachConfig(), Scenario("gripper_switch_fails_to_detect"));
  HoldAt(hardware, ViewingPose(), 1.0);
  ASSERT_EQ(hardware.faults().Log().size(), 1u);
  EXPECT_TRUE(hardware.faults().Log()[0].started);
  EXPECT_FALSE(hardware.faults().Log()[0].took_effect);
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
  // Repelled with m sqrt(2 mu g 0.35) = 0.35 N s: 2.3 m/s sideways as it falls 0.3 m onto the
  // table (0.25 s), then sliding: far more than 8 cm from where the clean release lands.
  EXPECT_GT((misplaced - where).head<2>().norm(), 0.08);
  EXPECT_EQ(faulty.faults().Log().at(0).kind, FaultKind::kObjectMisplacedOnShelf);
  HoldAt(faulty, ViewingPose(), 2.0);
  EXPECT_TRUE(faulty.faults().Log().at(0).took_effect);
}

TEST(SimFaultsTest, ObjectIsKnockedOffTheTable) {
  SimHardware hardware(TestWorld(), 6, ReachConfig(), Scenario("object_out_of_workspace"));
  const Eigen::Vector3d start = hardware.simulation().PackageState(0).pose.translation();
  hardware.Advance(0.9);
  EXPECT_LT((hardware.simulation().PackageState(0).pose.translation() - start).norm(), 0.01);
  hardware.Advance(0.2);
  // Knocked at t = 1 s with m sqrt(2 mu g 3.5 m): v0 = 7.4 m/s, no teleport: 0.1 s later it is
  // about v0 * 0.1 s = 0.7 m on its way (less what friction took).
  const double speed = std::sqrt(2.0 * 0.8 * 9.81 * 3.5);
  const Eigen::Vector3d early = hardware.simulation().PackageState(0).pose.translation();
  EXPECT_GT((early - start).head<2>().norm(), 0.3);
  EXPECT_LT((early - start).head<2>().norm(), speed * 0.1 + 0.01);
  hardware.Advance(3.0);
  const Eigen::Vector3d moved = hardware.simulation().PackageState(0).pose.translation();
  EXPECT_GT((moved - start).head<2>().norm(), 0.5);
  EXPECT_LT(moved.z(), 0.1) << "slid off the 0.6 x 0.8 m table onto the floor";
  EXPECT_TRUE(hardware.faults().Log().at(0).took_effect);
}

TEST(SimFaultsTest, CameraStopsResponding) {
  SimHardware hardware(TestWorld(), 7, ViewConfig(), Scenario("camera_stops"));
  hardware.arm().Fold(ArmFoldPose::kFoldedRight);
  HoldAt(hardware, ViewingPose(), 0.9);
  EXPECT_TRUE(hardware.tracker().Output().healthy);
  EXPECT_TRUE(hardware.tracker().Output().Has(kPackageMarker));
  HoldAt(hardware, ViewingPose(), 0.7);
  EXPECT_FALSE(hardware.tracker().Output().healthy);
  EXPECT_EQ(hardware.tracker().Status().health, DriverHealth::kNotResponding);
  EXPECT_TRUE(hardware.faults().Log().at(0).took_effect);
}

TEST(SimFaultsTest, MarkerOcclusionHidesMarkersInItsWindow) {
  SimHardware hardware(TestWorld(), 8, ViewConfig(), Scenario("marker_occlusion"));
  hardware.arm().Fold(ArmFoldPose::kFoldedRight);
  HoldAt(hardware, ViewingPose(), 0.9);
  EXPECT_TRUE(hardware.tracker().Output().Has(kPackageMarker));
  HoldAt(hardware, ViewingPose(), 1.5);  // t = 2.4 s, unseen since 1 s
  EXPECT_TRUE(hardware.tracker().Output().healthy);
  EXPECT_FALSE(hardware.tracker().Output().Has(kPackageMarker));
  HoldAt(hardware, ViewingPose(), 1.0);  // window ended at 3 s
  EXPECT_TRUE(hardware.tracker().Output().Has(kPackageMarker));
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

TEST(SimFaultsTest, ControllerFailureCorruptsCommandsWithoutRaisingAnyFlag) {
  SimHardware hardware(TestWorld(), 11, SimHardwareConfig{}, Scenario("controller_failure"));
  hardware.autopilot().EnableComputerControl();
  hardware.autopilot().Takeoff();
  hardware.Advance(2.1);
  // Level command, biased by 0.15 rad in roll and pitch.
  for (int i = 0; i < 600; ++i) {
    controllers::RpytCommand level;
    level.thrust = controllers::kGravity / hardware.sim_autopilot().TrueThrustGain();
    if (i % 10 == 0) hardware.autopilot().CommandRpyt(level);
    hardware.Step();
  }
  EXPECT_NEAR(hardware.autopilot().State().vehicle.pitch(), 0.15, 0.03);
  EXPECT_TRUE(hardware.faults().Log().at(0).took_effect);
  // The only flag the app could see: the autopilot driver reports nothing wrong.
  EXPECT_EQ(hardware.autopilot().Status().health, DriverHealth::kOk);
}

// Hovering on the autopilot's own position hold, then a rotor drops to a quarter of its thrust:
// the vehicle cannot hold its attitude and position, and a controller status monitor watching
// the hover sees a diverging tracker from the state alone.
TEST(SimFaultsTest, ADegradedMotorMakesTheTrackerDivergeAndTheMonitorSeesIt) {
  auto fly = [](const FaultScenario& scenario) {
    SimHardware hardware(TestWorld(), 12, SimHardwareConfig{}, scenario);
    hardware.autopilot().EnableComputerControl();
    hardware.autopilot().Takeoff();
    hardware.Advance(4.0);
    controllers::ReferencePoint hover;
    hover.position = hardware.autopilot().State().vehicle.position;
    controllers::ControllerStatusMonitor monitor;
    monitor.Activate();
    double worst = 0.0;
    for (int i = 0; i < 8000 && monitor.status() != controllers::ControllerStatus::kCritical; ++i) {
      hardware.Step();
      if (i % 20 == 0) {
        monitor.Update(0.02, hardware.autopilot().State().vehicle, hover, false, false);
        worst = std::max(worst, monitor.position_error());
      }
    }
    return std::tuple{monitor.status(), worst, hardware.faults().Log()};
  };
  const FaultScenario degraded = ParseFaultScenario(
      "[faults.controller_failure]\nwindow = [5.0, inf]\nmode = \"motor_degraded\"\n"
      "motor = 0\nefficiency = 0.25\n",
      "degraded.toml");
  const auto [healthy_status, healthy_error, healthy_log] = fly(FaultScenario{});
  EXPECT_NE(healthy_status, controllers::ControllerStatus::kCritical);
  EXPECT_LT(healthy_error, 0.05);
  const auto [status, error, log] = fly(degraded);
  EXPECT_EQ(status, controllers::ControllerStatus::kCritical);
  EXPECT_GT(error, 0.35);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_TRUE(log[0].took_effect);
}

// An ESC current limit below hover thrust: the vehicle sinks whatever the controller asks.
TEST(SimFaultsTest, SaturatedActuatorsCannotHoldAltitude) {
  const FaultScenario saturated = ParseFaultScenario(
      "[faults.controller_failure]\nwindow = [4.0, inf]\nmode = \"actuator_saturation\"\n"
      "max_thrust_command = 40\n",
      "saturated.toml");
  SimHardware hardware(TestWorld(), 13, SimHardwareConfig{}, saturated);
  hardware.autopilot().EnableComputerControl();
  hardware.autopilot().Takeoff();
  hardware.Advance(4.0);
  const double height = hardware.simulation().QuadrotorState().pose.translation().z();
  hardware.Advance(0.5);
  // At most 40 of ~49 hover units: a ≤ (40/49 - 1) g = -1.8 m/s² downwards, so it has sunk by
  // at least ~0.1 m in half a second.
  EXPECT_LT(hardware.simulation().QuadrotorState().pose.translation().z(), height - 0.1);
  EXPECT_TRUE(hardware.faults().Log().at(0).took_effect);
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

// `took_effect` feeds the confusion matrix: it used to be set whenever the drag was configured,
// so a wind of no mean and no gust, pushing with no force at all, was blamed like a storm.
TEST(SimFaultsTest, AWindFaultTakesEffectOnlyOnceItsForceIsNotZero) {
  const auto wind = [](const std::string& mean, const std::string& gust) {
    return ParseFaultScenario(
        "[scenario]\nname = \"wind\"\n[faults.wind_gusts]\nwindow = [0.5, 3.0]\n"
        "mean_velocity_mps = [" +
            mean + "]\ngust_std_mps = " + gust +
            "\ncorrelation_time_s = 2.0\ndrag_n_per_mps = 0.4\n",
        "wind.toml");
  };
  SimHardware still(TestWorld(), 12, SimHardwareConfig{}, wind("0.0, 0.0, 0.0", "0.0"));
  still.Advance(2.0);
  ASSERT_FALSE(still.faults().Log().empty());
  EXPECT_TRUE(still.faults().Log().at(0).started);  // injected ...
  EXPECT_EQ(still.WindForce(), Eigen::Vector3d::Zero());
  EXPECT_FALSE(still.faults().Log().at(0).took_effect);  // ... but it never pushed

  for (const auto& [mean, gust] :
       {std::pair{"2.0, 0.0, 0.0", "0.0"}, std::pair{"0.0, 0.0, 0.0", "1.0"}}) {
    SimHardware windy(TestWorld(), 12, SimHardwareConfig{}, wind(mean, gust));
    windy.Advance(2.0);
    ASSERT_FALSE(windy.faults().Log().empty()) << mean << " " << gust;
    EXPECT_NE(windy.WindForce(), Eigen::Vector3d::Zero());
    EXPECT_TRUE(windy.faults().Log().at(0).took_effect) << mean << " " << gust;
    EXPECT_NEAR(windy.faults().Log().at(0).effect_time_s, 0.5, 0.05) << mean << " " << gust;
  }
}

}  // namespace
}  // namespace sortie::hw::sim
