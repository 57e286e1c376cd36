// The plant's imperfections in the simulated drivers (world/plant.h): motion-capture latency,
// the autopilot's attitude bias and motor lag, battery sag, the pinhole camera with planar PnP,
// turbulence and seeded package placement, each asserted in physical units.
#include <gtest/gtest.h>

#include <cmath>

#include "hw/sim/battery_model.h"
#include "hw/sim/dryden_turbulence.h"
#include "hw/sim/motion_capture_model.h"
#include "hw/sim/planar_pnp.h"
#include "hw/sim/rotor_mixer.h"
#include "hw/sim/sim_hardware.h"
#include "tests/hw/sim/sim_hardware_test_world.h"

namespace sortie::hw::sim {
namespace {

using testing::HoldAt;
using testing::kPackageMarker;
using testing::TestWorld;
using testing::ViewingPose;

world::WorldDescription PlantWorld() {
  world::WorldDescription world = TestWorld();
  world.plant = world::PlantDescription::AllEnabled();
  return world;
}

// A body moving at 1 m/s along x: each delivered sample shows where it was latency_s before.
TEST(MotionCaptureLatencyTest, SamplesArriveLateAndStampedOnArrival) {
  MotionCaptureConfig config;
  config.position_noise_m = 0.0;
  config.dropout_start_probability = 0.0;
  config.latency_s = 0.008;
  MotionCaptureModel model(config, 1);
  int delivered = 0;
  for (int step = 0; step <= 200; ++step) {
    const double t = step * 1e-3;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation().x() = t;  // 1 m/s
    if (const auto sample = model.Update(t, pose, Eigen::Vector3d::UnitX(), false)) {
      ++delivered;
      EXPECT_NEAR(sample->stamp_s, t, 1e-9);
      EXPECT_NEAR(sample->pose.translation().x(), t - 0.008, 1e-9);  // 8 mm behind
    }
  }
  EXPECT_EQ(delivered, 20);  // samples taken at 0, 10, ..., 190 ms; the 200 ms one in flight
}

TEST(MotionCaptureLatencyTest, JitterVariesTheArrivalButKeepsTheOrder) {
  MotionCaptureConfig config;
  config.latency_s = 0.008;
  config.jitter_s = 0.002;
  config.dropout_start_probability = 0.0;
  MotionCaptureModel model(config, 2);
  double last_stamp = -1.0;
  double min_delay = 1.0, max_delay = 0.0;
  for (int step = 0; step <= 5000; ++step) {
    const double t = step * 1e-3;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation().x() = t;
    if (const auto sample = model.Update(t, pose, Eigen::Vector3d::UnitX(), false)) {
      EXPECT_GE(sample->stamp_s, last_stamp);
      last_stamp = sample->stamp_s;
      const double delay = t - sample->pose.translation().x();  // noise 1 mm ~ 1 ms
      min_delay = std::min(min_delay, delay);
      max_delay = std::max(max_delay, delay);
    }
  }
  EXPECT_LT(min_delay, 0.006);
  EXPECT_GT(max_delay, 0.010);
}

TEST(MotionCaptureFaultTest, FreezeRepeatsTheLastPoseAndLagDelaysIt) {
  MotionCaptureConfig config;
  config.position_noise_m = 0.0;
  config.dropout_start_probability = 0.0;
  MotionCaptureModel model(config, 3);
  auto at = [](double t) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation().x() = t;
    return pose;
  };
  for (int step = 0; step <= 100; ++step) model.Update(step * 1e-3, at(step * 1e-3), {}, false);
  model.set_fault(MotionCaptureFault::kFreeze);
  for (int step = 101; step <= 300; ++step) model.Update(step * 1e-3, at(step * 1e-3), {}, false);
  EXPECT_NEAR(model.Latest()->stamp_s, 0.3, 1e-9);                 // fresh stamps...
  EXPECT_NEAR(model.Latest()->pose.translation().x(), 0.1, 1e-9);  // ...of the pose at 0.1 s
  model.set_fault(MotionCaptureFault::kLag, 0.3);
  for (int step = 301; step <= 800; ++step) model.Update(step * 1e-3, at(step * 1e-3), {}, false);
  EXPECT_NEAR(model.Latest()->pose.translation().x(), 0.5, 1e-9);  // 0.3 s behind at 0.8 s
  EXPECT_GT(model.faulted_count(), 40u);
}

// The autopilot's attitude estimate is biased per seed; hovering level by its own estimate, the
// true attitude is off by minus the bias, so the accelerometer shows it.
TEST(AttitudeBiasTest, TheReportedAttitudeIsOffByTheSeedsBias) {
  world::WorldDescription world = TestWorld();
  world.plant.attitude_bias.enabled = true;
  SimHardware hardware(world, 5);
  const Eigen::Vector2d bias = hardware.sim_autopilot().config().attitude_bias_rad;
  EXPECT_GT(bias.norm(), 1e-4);
  EXPECT_LT(bias.cwiseAbs().maxCoeff(), 5.0 * world.plant.attitude_bias.sigma_rad);
  hardware.autopilot().EnableComputerControl();
  hardware.autopilot().Takeoff();
  hardware.Advance(6.0);
  const Eigen::Vector3d truth =
      controllers::EulerFromRotation(hardware.simulation().QuadrotorState().pose.linear());
  const AutopilotState reported = hardware.autopilot().State();
  EXPECT_NEAR(reported.vehicle.roll() - truth.x(), bias.x(), 1e-9);
  EXPECT_NEAR(reported.vehicle.pitch() - truth.y(), bias.y(), 1e-9);
  SimHardware other(world, 6);
  EXPECT_NE(other.sim_autopilot().config().attitude_bias_rad, bias);
}

TEST(MotorLagTest, ThrustRisesWithTheMotorTimeConstant) {
  world::WorldDescription world = TestWorld();
  world.plant.motor_lag.enabled = true;
  world.start_pose = world::MakePose(Eigen::Vector3d(0.0, 0.0, 1.5));
  SimHardware hardware(world, 7);
  hardware.autopilot().EnableComputerControl();
  // Airborne: a hover command puts the autopilot in flight at the start pose.
  hardware.sim_autopilot().Takeoff();
  hardware.Advance(0.03);
  controllers::RpytCommand command;
  command.thrust = 80.0;
  hardware.autopilot().CommandRpyt(command);
  hardware.Advance(0.02);  // the command latency
  const double commanded = hardware.sim_autopilot().thrust_model().Force(80.0, 100.0);
  const double mass = hardware.simulation().RobotMass();
  const double g = world.gravity;
  const double a0 = hardware.simulation().QuadrotorAcceleration().z();
  hardware.Advance(0.04);  // one time constant
  const double a1 = hardware.simulation().QuadrotorAcceleration().z();
  const double final_acceleration = commanded / mass - g;
  EXPECT_LT(a0, 0.6 * final_acceleration);
  EXPECT_NEAR((a1 - a0) / (final_acceleration - a0), 1.0 - std::exp(-1.0), 0.1);
}

TEST(BatterySagTest, TheThrustGainFallsAsTheThrottleRises) {
  ThrustModelConfig config;
  config.load_sag.enabled = true;
  const ThrustModel sagging(config);
  const ThrustModel ideal{ThrustModelConfig{}};
  const double mass = 2.59;
  EXPECT_LT(sagging.ThrustGain(100.0, mass, 70.0), sagging.ThrustGain(100.0, mass, 40.0));
  EXPECT_DOUBLE_EQ(ideal.ThrustGain(100.0, mass, 70.0), ideal.ThrustGain(100.0, mass, 40.0));
  // At hover (I = 13.5 A): (1 - 13.5 * 0.03 / 22.2)^2 = 0.9638.
  const double hover_force = config.load_sag.hover_force_n;
  EXPECT_NEAR(sagging.SagFactor(hover_force), std::pow(1.0 - 13.5 * 0.03 / 22.2, 2), 1e-12);
}

TEST(RotorMixerTest, AHealthyMixerReproducesTheWrenchAndAWeakRotorDoesNot) {
  const RotorMixer mixer;
  const RotorWrench asked{25.0, Eigen::Vector3d(0.2, -0.1, 0.05)};
  const RotorWrench healthy = mixer.Apply(asked, Eigen::Vector4d::Ones(), 20.0);
  EXPECT_NEAR(healthy.thrust, 25.0, 1e-9);
  EXPECT_NEAR((healthy.torque - asked.torque).norm(), 0.0, 1e-9);
  const RotorWrench weak =
      mixer.Apply({25.0, Eigen::Vector3d::Zero()}, Eigen::Vector4d(0.25, 1.0, 1.0, 1.0), 20.0);
  EXPECT_NEAR(weak.thrust, 25.0 * (3.25 / 4.0), 1e-9);
  // Rotor 0 (front-left) weak: the vehicle rolls right (negative τx) and pitches nose down...
  EXPECT_LT(weak.torque.x(), -0.5);
  EXPECT_GT(weak.torque.y(), 0.5);
}

TEST(PlanarPnpTest, RecoversThePoseFromExactCorners) {
  PinholeIntrinsics k;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix() *
      Eigen::AngleAxisd(3.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.1, -0.05, 1.2);
  std::array<Eigen::Vector2d, 4> pixels;
  const auto corners = MarkerCorners(0.06);
  for (int i = 0; i < 4; ++i) pixels[i] = *k.Project(pose * corners[i]);
  const std::optional<Eigen::Isometry3d> solved = SolvePlanarPnp(pixels, 0.06, k);
  ASSERT_TRUE(solved.has_value());
  EXPECT_NEAR((solved->translation() - pose.translation()).norm(), 0.0, 1e-8);
  EXPECT_NEAR(Eigen::AngleAxisd(solved->linear().transpose() * pose.linear()).angle(), 0.0, 1e-8);
}

// With the pinhole camera the marker's pose error comes from pixel noise: larger further away.
TEST(PinholeCameraTest, PoseErrorGrowsWithDistanceAndSmallMarkersAreNotDetected) {
  CameraConfig config;
  config.pinhole.enabled = true;
  config.pinhole.pixel_noise_px = 0.3;
  CameraModel camera(config, 9);
  auto depth_error = [&](double distance) {
    MarkerInWorld marker;
    marker.id = 1;
    marker.size_m = 0.06;
    // The camera at the origin looking along world x (optical z = world x).
    Eigen::Isometry3d camera_in_world = Eigen::Isometry3d::Identity();
    camera_in_world.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    marker.pose = world::FaceFrame(Eigen::Vector3d::Constant(0.05), world::BoxFace::kMinusX);
    marker.pose.translation() = Eigen::Vector3d(distance, 0.0, 0.0);
    double sum = 0.0;
    int count = 0;
    for (int i = 0; i < 200; ++i) {
      const std::vector<MarkerDetection> seen =
          camera.Observe(camera_in_world, std::span(&marker, 1),
                         [](const Eigen::Vector3d&, const Eigen::Vector3d&) { return true; });
      if (seen.empty()) continue;
      const Eigen::Vector3d truth = (camera_in_world.inverse() * marker.pose).translation();
      sum += std::abs(seen[0].pose_in_camera.translation().z() - truth.z());
      ++count;
    }
    return std::pair{count, count > 0 ? sum / count : 0.0};
  };
  const auto [near_count, near_error] = depth_error(0.5);
  const auto [far_count, far_error] = depth_error(2.0);
  const auto [too_far_count, unused] = depth_error(3.5);
  EXPECT_EQ(near_count, 200);
  EXPECT_EQ(far_count, 200);
  EXPECT_GT(near_error, 1e-5);
  // Depth from a marker's image size: σ_z ∝ z² (z / f per pixel times z / s): ~16× for 4× the
  // distance.
  EXPECT_GT(far_error, 8.0 * near_error);
  // 6 cm at 3.5 m is 4 × 19.6 px = 78 px of perimeter, above 0.03 × 1280 = 38 px: still seen...
  EXPECT_EQ(too_far_count, 200);
  // ...but not at 8 m (34 px), even inside the range.
  CameraConfig long_range = config;
  long_range.max_range_m = 10.0;
  camera = CameraModel(long_range, 9);
  EXPECT_EQ(depth_error(8.0).first, 0);
}

TEST(PinholeCameraTest, SimTrackerDeliversFramesLate) {
  world::WorldDescription world = TestWorld();
  world.plant.camera.enabled = true;
  SimHardwareConfig config;
  config.initial_joints = config.arm.folded_right;
  SimHardware hardware(world, 10, config);
  HoldAt(hardware, ViewingPose(), 0.04);  // first frame at t = 0, delivered at 0.05 s
  EXPECT_FALSE(hardware.tracker().Output().Has(kPackageMarker));
  HoldAt(hardware, ViewingPose(), 0.02);
  const TrackerOutput output = hardware.tracker().Output();  // Find points into it
  const TrackedMarker* marker = output.Find(kPackageMarker);
  ASSERT_NE(marker, nullptr);
  const world::Package& package = hardware.world().packages[0];
  const Eigen::Isometry3d truth = (ViewingPose() * world.robot.camera_in_body).inverse() *
                                  hardware.simulation().MarkerPose(package.marker_id).value();
  EXPECT_NEAR((marker->pose_in_camera.translation() - truth.translation()).norm(), 0.0, 0.03);
}

TEST(TurbulenceTest, TheWindHasTheDeclaredStandardDeviation) {
  world::TurbulenceConfig config;
  config.enabled = true;
  DrydenTurbulence turbulence(config, 11);
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  const int steps = 200000;  // 200 s at 1 kHz, ~130 correlation times
  for (int i = 0; i < steps; ++i) sum_sq += turbulence.Step(1e-3, 0.0).cwiseAbs2();
  const Eigen::Vector3d sigma = (sum_sq / steps).cwiseSqrt();
  EXPECT_NEAR(sigma.x(), 0.15, 0.03);
  EXPECT_NEAR(sigma.z(), 0.10, 0.02);
}

TEST(PackagePlacementTest, EachSeedPlacesThePackagesWithinTheDeclaredRange) {
  world::WorldDescription world = TestWorld();
  world.plant.package_placement.enabled = true;
  const Eigen::Vector3d declared = world.packages[0].pose.translation();
  SimHardware a(world, 12), b(world, 13), a_again(world, 12);
  const Eigen::Vector3d pa = a.world().packages[0].pose.translation();
  const Eigen::Vector3d pb = b.world().packages[0].pose.translation();
  EXPECT_EQ(pa, a_again.world().packages[0].pose.translation());
  EXPECT_GT((pa - pb).norm(), 1e-4);
  EXPECT_LE((pa - declared).head<2>().cwiseAbs().maxCoeff(), 0.03);
  EXPECT_EQ(pa.z(), declared.z());
  EXPECT_EQ(a.simulation().PackageState(0).pose.translation(), pa);
}

TEST(FullPlantTest, SameSeedSameStateBitForBit) {
  auto fly = [](std::uint64_t seed) {
    SimHardware hardware(PlantWorld(), seed);
    hardware.autopilot().EnableComputerControl();
    hardware.autopilot().Takeoff();
    hardware.Advance(3.0);
    return hardware.StateHash();
  };
  EXPECT_EQ(fly(21), fly(21));
  EXPECT_NE(fly(21), fly(22));
}

// Hovering in the full plant: the built-in position hold keeps the vehicle within centimetres,
// not exactly (turbulence, drag, bias, lag).
TEST(FullPlantTest, TheBuiltInHoverHoldsWithinCentimetresNotExactly) {
  SimHardware hardware(PlantWorld(), 23);
  hardware.autopilot().EnableComputerControl();
  hardware.autopilot().Takeoff();
  hardware.Advance(5.0);
  const Eigen::Vector3d start = hardware.simulation().QuadrotorState().pose.translation();
  double max_excursion = 0.0;
  for (int i = 0; i < 5000; ++i) {
    hardware.Step();
    max_excursion = std::max(
        max_excursion,
        (hardware.simulation().QuadrotorState().pose.translation() - start).head<2>().norm());
  }
  EXPECT_GT(max_excursion, 0.002);
  EXPECT_LT(max_excursion, 0.3);
}

}  // namespace
}  // namespace sortie::hw::sim
