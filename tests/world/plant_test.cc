// The plant's imperfections in world/ (world/plant.h): the [plant] section of a world file, and
// what the aerodynamics and the magnet do to the Bullet bodies, in physical units.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/world/world_test_helpers.h"
#include "world/aerodynamics.h"
#include "world/plant.h"
#include "world/simulation.h"
#include "world/world_file.h"

namespace sortie::world {
namespace {

using testing::EmptyWorld;
using testing::HoldController;
using testing::IdealWarehouse;
using testing::WorldsDir;

constexpr std::string_view kMinimal = R"(
name = "plant_test"
[start]
position = [0.0, 0.0, 0.15]
)";

WorldDescription Parse(const std::string& plant) {
  return ParseWorldFile(std::string(kMinimal) + plant, "plant_test.toml");
}

TEST(PlantSectionTest, AWorldWithoutPlantIsIdeal) {
  const WorldDescription world = Parse("");
  EXPECT_FALSE(world.plant.rotor_drag.enabled);
  EXPECT_FALSE(world.plant.magnet.enabled);
  EXPECT_FALSE(world.plant.camera.enabled);
}

TEST(PlantSectionTest, ATableTurnsItsEffectOnAndKeysOverrideDefaults) {
  const WorldDescription world = Parse(R"(
[plant.rotor_drag]
coefficient_s_per_m = 0.05
[plant.magnet]
enabled = false
holding_force_n = 10
[plant.package_placement]
position_jitter_m = [0.01, 0.02]
)");
  EXPECT_TRUE(world.plant.rotor_drag.enabled);
  EXPECT_DOUBLE_EQ(world.plant.rotor_drag.coefficient_s_per_m, 0.05);
  EXPECT_FALSE(world.plant.magnet.enabled);
  EXPECT_DOUBLE_EQ(world.plant.magnet.holding_force_n, 10.0);
  EXPECT_TRUE(world.plant.package_placement.enabled);
  EXPECT_DOUBLE_EQ(world.plant.package_placement.position_jitter_m.y(), 0.02);
  EXPECT_DOUBLE_EQ(world.plant.package_placement.yaw_jitter_rad, 0.15);  // default kept
  EXPECT_FALSE(world.plant.turbulence.enabled);
}

TEST(PlantSectionTest, BadPlantInputNamesTheKeyAndLine) {
  auto error_of = [](const std::string& text) -> WorldFileError {
    try {
      Parse(text);
    } catch (const WorldFileError& error) {
      return error;
    }
    ADD_FAILURE() << "no error for " << text;
    return WorldFileError("", "", "");
  };
  const WorldFileError unknown_effect = error_of("[plant.vortex_ring]\nenabled = true\n");
  EXPECT_EQ(unknown_effect.key(), "plant.vortex_ring");
  EXPECT_EQ(unknown_effect.line(), 5);
  const WorldFileError unknown_key = error_of("[plant.magnet]\nstrength = 3\n");
  EXPECT_EQ(unknown_key.key(), "plant.magnet.strength");
  EXPECT_NE(std::string(unknown_key.what()).find("holding_force_n"), std::string::npos);
  const WorldFileError range = error_of("[plant.motor_lag]\ntime_constant_s = -1\n");
  EXPECT_EQ(range.key(), "plant.motor_lag.time_constant_s");
  const WorldFileError type = error_of("[plant.camera]\nenabled = \"yes\"\n");
  EXPECT_EQ(type.key(), "plant.camera.enabled");
}

TEST(PlantSectionTest, TheShippedWarehouseHasEveryEffectOn) {
  const PlantDescription plant = LoadWorldFile(WorldsDir() / "warehouse.toml").plant;
  for (const bool enabled :
       {plant.rotor_drag.enabled, plant.body_drag.enabled, plant.ground_effect.enabled,
        plant.downwash.enabled, plant.magnet.enabled, plant.package_placement.enabled,
        plant.turbulence.enabled, plant.motion_capture.enabled, plant.attitude_bias.enabled,
        plant.motor_lag.enabled, plant.battery_sag.enabled, plant.camera.enabled}) {
    EXPECT_TRUE(enabled);
  }
}

TEST(AerodynamicsTest, GroundEffectFollowsCheesemanBennett) {
  GroundEffectConfig config;
  config.enabled = true;
  const double r = config.rotor_radius_m;
  EXPECT_NEAR(GroundEffectGain(r, config), 1.0 / (1.0 - 1.0 / 16.0), 1e-12);  // z = R
  EXPECT_NEAR(GroundEffectGain(0.1 * r, config), 1.0 / (1.0 - 0.25), 1e-12);  // clamped at R/2
  EXPECT_LT(GroundEffectGain(10.0 * r, config), 1.001);
  config.enabled = false;
  EXPECT_EQ(GroundEffectGain(r, config), 1.0);
}

TEST(AerodynamicsTest, HoverInducedVelocityFromMomentumTheory) {
  DownwashConfig config;
  config.enabled = true;
  // 25 N over four 0.165 m rotors: v_h = sqrt(25 / (2 rho 4 pi 0.165^2)).
  const double expected =
      std::sqrt(25.0 / (2.0 * kAirDensity * 4.0 * std::numbers::pi * 0.165 * 0.165));
  EXPECT_NEAR(InducedVelocity(25.0, config), expected, 1e-12);
  EXPECT_NEAR(expected, 5.5, 0.05);  // m/s
}

// The robot held 0.3 m above the floor with exactly its weight of thrust gains (gain - 1) g of
// upward acceleration over what it does with ground effect off.
TEST(AerodynamicsTest, GroundEffectLiftsAVehicleCloseToTheFloor) {
  auto climb = [](bool ground_effect) {
    WorldDescription world = EmptyWorld();
    world.plant.ground_effect.enabled = ground_effect;
    world.start_pose = MakePose({0.0, 0.0, 0.3});
    Simulation sim(world, {}, 0.0, 0.0);  // arm stretched forward, 0.2 m above the floor
    sim.SetRotorWrench(sim.RobotMass() * world.gravity, Eigen::Vector3d::Zero());
    sim.Step();
    const AerodynamicsState first = sim.Aerodynamics();
    sim.StepMany(99);
    return std::pair{sim.QuadrotorState().linear_velocity.z(), first};
  };
  const auto [with, state] = climb(true);
  const auto [without, unused] = climb(false);
  EXPECT_NEAR(state.height_over_surface, 0.3, 1e-6);
  const double gain = 1.0 / (1.0 - std::pow(0.165 / (4.0 * 0.3), 2));
  EXPECT_NEAR(state.ground_effect_gain, gain, 1e-9);
  // Over 0.1 s (the height changes by ~1 mm): Δv = (gain - 1) g t on the whole robot.
  EXPECT_NEAR(with - without, (gain - 1.0) * 9.81 * 0.1, 0.003);
}

// Flying sideways at 1 m/s with hover thrust, the rotor drag is k T v against the motion.
TEST(AerodynamicsTest, RotorDragOpposesTheAirspeedInTheRotorPlane) {
  WorldDescription world = EmptyWorld();
  world.plant.rotor_drag.enabled = true;
  world.start_pose = MakePose({0.0, 0.0, 1.5});
  Simulation sim(world, {}, 0.0, 0.0);
  const double thrust = sim.RobotMass() * world.gravity;
  sim.SetQuadrotorState(
      {MakePose({0.0, 0.0, 1.5}), Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d::Zero()});
  sim.SetRotorWrench(thrust, Eigen::Vector3d::Zero());
  sim.Step();
  const Eigen::Vector3d drag = sim.Aerodynamics().rotor_drag;
  EXPECT_NEAR(drag.x(), -0.04 * thrust * 1.0, 1e-6);
  EXPECT_NEAR(drag.z(), 0.0, 1e-9);  // nothing along the thrust axis
  // Against a 1 m/s headwind at rest the drag pushes downwind.
  sim.SetQuadrotorState(
      {MakePose({0.0, 0.0, 1.5}), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  sim.SetWindVelocity(Eigen::Vector3d(0.0, 1.0, 0.0));
  sim.Step();
  EXPECT_NEAR(sim.Aerodynamics().rotor_drag.y(), 0.04 * thrust, 0.01);
}

TEST(AerodynamicsTest, BodyDragIsQuadraticInAirspeed) {
  BodyDragConfig config;
  config.enabled = true;
  const Eigen::Matrix3d level = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d one = BodyDragForce(Eigen::Vector3d(1.0, 0.0, 0.0), level, config);
  const Eigen::Vector3d two = BodyDragForce(Eigen::Vector3d(2.0, 0.0, 0.0), level, config);
  EXPECT_NEAR(one.x(), -0.5 * kAirDensity * 0.05, 1e-12);
  EXPECT_NEAR(two.x(), 4.0 * one.x(), 1e-12);
  const Eigen::Vector3d down = BodyDragForce(Eigen::Vector3d(0.0, 0.0, -1.0), level, config);
  EXPECT_NEAR(down.z(), 0.5 * kAirDensity * 0.15, 1e-12);
}

// Hovering 0.45 m above a package on the table, the jet presses it down with ½ ρ C_d A u².
TEST(AerodynamicsTest, DownwashPressesOnAPackageBelowTheRotors) {
  WorldDescription world = IdealWarehouse();
  world.plant.downwash.enabled = true;
  const Package& package = world.packages[0];
  const Eigen::Vector3d above = package.pose.translation() + Eigen::Vector3d(0.0, 0.0, 0.45);
  world.start_pose = MakePose(above);
  Simulation sim(world, {}, -0.5, 0.0);  // arm raised, away from the package
  const double thrust = sim.RobotMass() * world.gravity;
  sim.SetRotorWrench(thrust, Eigen::Vector3d::Zero());
  sim.Step();
  const Eigen::Vector3d force = sim.Aerodynamics().downwash_on_package.at(0);
  DownwashConfig config = world.plant.downwash;
  const double distance = 0.45;  // body centre to package centre, along the jet
  const double u = 2.0 * InducedVelocity(thrust, config) * config.core_length_m / distance;
  const double area = package.size.x() * package.size.y();
  EXPECT_NEAR(force.z(), -0.5 * kAirDensity * config.drag_coefficient * area * u * u, 0.02);
  EXPECT_NEAR(force.head<2>().norm(), 0.0, 1e-6);
  // The farthest package (0.9 m to the side) feels next to nothing.
  EXPECT_LT(sim.Aerodynamics().downwash_on_package.at(3).norm(), 0.05 * std::abs(force.z()));
}

// The magnet holds the package with its holding force; weakened below the load, the plate comes
// off and the package falls. The contact switch reads the plate, not the attachment.
TEST(MagnetTest, AWeakenedMagnetLetsThePackageFallByItsOwnLoad) {
  WorldDescription world = IdealWarehouse();
  world.plant.magnet.enabled = true;
  const Package& package = world.packages[0];
  const Eigen::Isometry3d plate = package.pose * package.plate_in_package;
  const Eigen::Vector3d grasp = plate.translation() + plate.linear().col(2) * 0.01 -
                                EndEffectorInBody(world.robot, 0.0, 0.0).position;
  world.start_pose = MakePose(grasp);
  Simulation sim(world, {}, 0.0, 0.0);
  HoldController hold;
  hold.Hold(sim, grasp, 0.3);
  EXPECT_FALSE(sim.Gripper().switch_pressed);  // 1 cm away: not touching
  sim.SetGripperEngaged(true);
  sim.Step();
  ASSERT_EQ(sim.Gripper().attached_package, std::optional<int>(0));
  const Eigen::Vector3d lifted = grasp + Eigen::Vector3d(-0.1, 0.0, 0.2);
  hold.FlyTo(sim, lifted, 0.5, 1.0);
  ASSERT_EQ(sim.Gripper().attached_package, std::optional<int>(0)) << "24 N holds 0.15 kg";
  EXPECT_TRUE(sim.Gripper().switch_pressed);  // pulled flush
  // Hanging from a vertical plate: shear m g over the friction plus the prying moment m g l over
  // half the plate edge (l: plate to centre of mass, half the package depth).
  const double weight = package.mass * world.gravity;
  const double expected = weight / world.plant.magnet.shear_friction +
                          weight * 0.5 * package.size.x() / (0.5 * package.plate_size);
  EXPECT_NEAR(sim.Magnet().demand, expected, 0.25 * expected);
  const double carried_z = sim.PackageState(0).pose.translation().z();

  sim.SetMagnetHoldingForce(0.5);
  hold.Hold(sim, lifted, 0.01);
  EXPECT_EQ(sim.Magnet().pull_offs, 1);
  EXPECT_FALSE(sim.Gripper().attached_package.has_value());
  EXPECT_TRUE(sim.Gripper().engaged);  // still commanded to hold
  hold.Hold(sim, lifted, 0.5);
  EXPECT_LT(sim.PackageState(0).pose.translation().z(), carried_z - 0.15) << "fell";
  EXPECT_FALSE(sim.Gripper().attached_package.has_value()) << "no re-attach to a falling plate";
  EXPECT_FALSE(sim.Gripper().switch_pressed);
}

// Without the plant's magnet the attachment is the ideal latch (the rigid-body specification).
TEST(MagnetTest, WithoutThePlantMagnetNothingPullsOff) {
  WorldDescription world = IdealWarehouse();
  world.start_pose = MakePose({0.0, 0.0, 1.0});
  Simulation sim(world);
  EXPECT_EQ(sim.Magnet().holding_force, 0.0);
  EXPECT_EQ(sim.Magnet().pull_offs, 0);
}

TEST(PackageImpulseTest, AKnockSlidesThePackageAsFrictionAllows) {
  WorldDescription world = IdealWarehouse();
  world.start_pose = MakePose({-1.0, 0.0, 0.15});
  Simulation sim(world);
  sim.Advance(0.5);
  const Eigen::Vector3d start = sim.PackageState(1).pose.translation();
  // v0 = 0.5 m/s: a box sliding on mu = 0.8 stops after v0^2 / (2 mu g) = 1.6 cm.
  const Package& package = world.packages[1];
  sim.ApplyPackageImpulse(1, Eigen::Vector3d(package.mass * 0.5, 0.0, 0.0));
  sim.Advance(1.0);
  const Eigen::Vector3d moved = sim.PackageState(1).pose.translation() - start;
  EXPECT_NEAR(moved.x(), 0.25 / (2.0 * package.friction * world.gravity), 0.01);
  EXPECT_NEAR(moved.y(), 0.0, 0.003);
}

}  // namespace
}  // namespace sortie::world
