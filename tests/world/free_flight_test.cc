// Analytic free flight (world/free_flight.h) and its use by the Simulation
// (SimulationConfig::free_flight): the articulated dynamics on their own (free fall, hover,
// joints at the speed and torque limits, momentum and energy without external forces), then the
// Simulation flying analytically and handing over to Bullet near contacts and back, compared with
// Bullet alone, and deterministic across handovers.
#include "world/free_flight.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include "tests/world/world_test_helpers.h"
#include "world/octree_builder.h"
#include "world/simulation.h"

namespace sortie::world {
namespace {

using testing::EmptyWorld;
using testing::HoldController;
using testing::IdealWarehouse;

constexpr double kHalfPi = std::numbers::pi / 2.0;
constexpr double kStep = 1e-3;

SimulationConfig Bullet() {
  SimulationConfig config;
  config.free_flight = false;
  return config;
}

SimulationConfig FreeFlight() {
  SimulationConfig config;
  config.free_flight = true;
  return config;
}

// The robot of robot_model.h as the Simulation builds it (read back through the model of a
// Simulation would need its internals; these are the same mass properties rebuilt here).
FreeFlightModel RobotModel(double gravity = 9.81) {
  const RobotDescription robot;
  FreeFlightModel model;
  model.link_count = 3;
  model.links[0].mass = robot.body_mass;
  model.links[0].inertia_diagonal = robot.body_inertia_diagonal;
  model.shoulder_in_body = robot.shoulder_in_body;
  model.elbow_in_body_at_zero =
      robot.shoulder_in_body + robot.upper_arm_length * Eigen::Vector3d::UnitX();
  Eigen::Isometry3d along_x = Eigen::Isometry3d::Identity();
  along_x.linear() = Eigen::AngleAxisd(kHalfPi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  model.links[1].mass = robot.upper_arm_mass;
  model.links[1].inertia_diagonal = {6e-4, 6e-4, 6e-6};
  model.links[1].frame_at_zero = along_x;
  model.links[1].frame_at_zero.translation() =
      robot.shoulder_in_body + 0.5 * robot.upper_arm_length * Eigen::Vector3d::UnitX();
  model.links[1].joints = 1;
  model.links[2].mass = robot.forearm_mass + robot.gripper_mass;
  model.links[2].inertia_diagonal = {1e-3, 1e-3, 4e-5};
  model.links[2].frame_at_zero = along_x;
  model.links[2].frame_at_zero.translation() =
      model.elbow_in_body_at_zero + 0.2 * Eigen::Vector3d::UnitX();
  model.links[2].joints = 2;
  model.gravity = {0.0, 0.0, -gravity};
  return model;
}

double TotalMass(const FreeFlightModel& model) {
  double mass = 0.0;
  for (int i = 0; i < model.link_count; ++i) mass += model.links[static_cast<std::size_t>(i)].mass;
  return mass;
}

double KineticEnergy(const FreeFlightModel& model, const FreeFlightState& state) {
  Eigen::Matrix<double, 8, 1> u;
  u << state.linear_velocity, state.angular_velocity, state.joint_rates;
  return 0.5 * u.dot(FreeFlightMassMatrix(model, state) * u);
}

TEST(FreeFlightTest, MassMatrixIsSymmetricPositiveDefiniteWithTheTotalMassInItsLinearBlock) {
  const FreeFlightModel model = RobotModel();
  FreeFlightState state;
  state.joints = {0.4, -0.7};
  state.body_pose = MakePose({0.3, 0.1, 1.0}, 0.1, -0.2, 0.5);
  const Eigen::Matrix<double, 8, 8> mass = FreeFlightMassMatrix(model, state);
  EXPECT_LT((mass - mass.transpose()).norm(), 1e-12);
  using Matrix8d = Eigen::Matrix<double, 8, 8>;
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix8d>(mass).eigenvalues().minCoeff(), 0.0);
  EXPECT_LT((mass.topLeftCorner<3, 3>() - TotalMass(model) * Eigen::Matrix3d::Identity()).norm(),
            1e-12);
}

TEST(FreeFlightTest, FreeFallIsSemiImplicitEulerUnderGravityWithTheArmHeldStill) {
  const FreeFlightModel model = RobotModel();
  FreeFlightState state;
  state.body_pose = MakePose({0.0, 0.0, 2.5});
  state.joints = {0.3, 0.5};
  FreeFlightInput input;
  input.max_motor_impulse = 2.5 * kStep;
  const int steps = 500;
  for (int i = 0; i < steps; ++i) state = StepFreeFlight(model, state, input, kStep).state;
  // z = z0 - g dt^2 n (n + 1) / 2, v = -g n dt; gravity acts on every link alike.
  EXPECT_NEAR(state.body_pose.translation().z(),
              2.5 - 9.81 * kStep * kStep * steps * (steps + 1) / 2, 1e-9);
  EXPECT_NEAR(state.linear_velocity.z(), -9.81 * steps * kStep, 1e-9);
  EXPECT_NEAR(state.angular_velocity.norm(), 0.0, 1e-9);
  EXPECT_NEAR(state.joints(0), 0.3, 1e-9);
  EXPECT_NEAR(state.joints(1), 0.5, 1e-9);
}

TEST(FreeFlightTest, ThrustEqualToTheWeightWithTheBalancingTorqueHovers) {
  const FreeFlightModel model = RobotModel();
  FreeFlightState state;
  state.body_pose = MakePose({0.0, 0.0, 1.5});
  state.joints = {kHalfPi, 0.0};  // arm straight down, its weight 0.12 m ahead of the centre
  const double arm_mass = TotalMass(model) - model.links[0].mass;
  FreeFlightInput input;
  input.body_force = {0.0, 0.0, TotalMass(model) * 9.81};
  input.body_torque = {0.0, -arm_mass * 9.81 * model.shoulder_in_body.x(), 0.0};
  input.max_motor_impulse = 2.5 * kStep;
  input.motor_rate = {0.0, 0.0};
  for (int i = 0; i < 2000; ++i) state = StepFreeFlight(model, state, input, kStep).state;
  EXPECT_NEAR((state.body_pose.translation() - Eigen::Vector3d(0.0, 0.0, 1.5)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(state.linear_velocity.norm(), 0.0, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(state.body_pose.linear()).angle(), 0.0, 1e-9);
}

TEST(FreeFlightTest, AMotorWithinItsTorqueReachesItsTargetRateInOneStep) {
  const FreeFlightModel model = RobotModel(0.0);
  FreeFlightState state;
  state.joints = {0.2, 0.1};
  FreeFlightInput input;
  input.motor_rate = {0.02, -0.02};  // about 1 mN m s for the arm's ~0.03 kg m^2
  input.max_motor_impulse = 2.5 * kStep;
  const FreeFlightStepResult result = StepFreeFlight(model, state, input, kStep);
  EXPECT_NEAR(result.state.joint_rates(0), 0.02, 1e-12);
  EXPECT_NEAR(result.state.joint_rates(1), -0.02, 1e-12);
  EXPECT_LT(result.motor_impulse.cwiseAbs().maxCoeff(), input.max_motor_impulse);
  // The body reacts: zero total momentum before, zero after (the motors are internal; the
  // momentum of the new velocities in the configuration the impulses acted in).
  FreeFlightState after = state;
  after.linear_velocity = result.state.linear_velocity;
  after.angular_velocity = result.state.angular_velocity;
  after.joint_rates = result.state.joint_rates;
  const auto [linear, angular] = FreeFlightMomentum(model, after);
  EXPECT_LT(linear.norm(), 1e-12);
  EXPECT_LT(angular.norm(), 1e-12);
  EXPECT_GT(result.state.angular_velocity.norm(), 1e-3);
}

TEST(FreeFlightTest, ATorqueLimitedMotorAppliesItsLimitAndFallsShortOfTheTarget) {
  const FreeFlightModel model = RobotModel(0.0);
  FreeFlightState state;
  FreeFlightInput input;
  input.motor_rate = {0.7, 0.0};
  input.max_motor_impulse = 0.002 * kStep;  // 2 mN m
  double previous = 0.0;
  for (int i = 0; i < 100; ++i) {
    const FreeFlightStepResult result = StepFreeFlight(model, state, input, kStep);
    EXPECT_DOUBLE_EQ(result.motor_impulse(0), input.max_motor_impulse);
    EXPECT_LE(std::abs(result.motor_impulse(1)), input.max_motor_impulse * (1.0 + 1e-9));
    EXPECT_GT(result.state.joint_rates(0), previous);  // still accelerating
    EXPECT_LT(result.state.joint_rates(0), 0.7);
    previous = result.state.joint_rates(0);
    state = result.state;
  }
}

TEST(FreeFlightTest, WithoutGravityOrInputsMomentumIsConservedAndEnergyBounded) {
  const FreeFlightModel model = RobotModel(0.0);
  FreeFlightState state;
  state.body_pose = MakePose({0.5, -0.2, 1.0}, 0.1, 0.2, 0.3);
  state.linear_velocity = {0.3, -0.1, 0.2};
  state.angular_velocity = {0.4, -0.8, 1.1};
  state.joints = {0.5, -0.4};
  state.joint_rates = {0.6, -0.9};
  const FreeFlightInput input;  // motors off: max impulse 0, the joints swing freely
  const auto [linear0, angular0] = FreeFlightMomentum(model, state);
  const double energy0 = KineticEnergy(model, state);
  double worst_linear = 0.0, worst_angular = 0.0, worst_energy = 0.0;
  double elbow_low = state.joints(1), elbow_high = state.joints(1);
  for (int i = 0; i < 3000; ++i) {
    state = StepFreeFlight(model, state, input, kStep).state;
    elbow_low = std::min(elbow_low, state.joints(1));
    elbow_high = std::max(elbow_high, state.joints(1));
    const auto [linear, angular] = FreeFlightMomentum(model, state);
    worst_linear = std::max(worst_linear, (linear - linear0).norm());
    worst_angular = std::max(worst_angular, (angular - angular0).norm());
    worst_energy = std::max(worst_energy, std::abs(KineticEnergy(model, state) - energy0));
  }
  // The first-order step conserves them to O(dt) with a bounded error (symplectic Euler).
  EXPECT_LT(worst_linear, 1e-3 * linear0.norm());
  EXPECT_LT(worst_angular, 1e-2 * angular0.norm());
  EXPECT_LT(worst_energy, 1e-2 * energy0);
  EXPECT_GT(elbow_high - elbow_low, 0.1);  // the elbow did swing
  RecordProperty("elbow_range_rad", std::to_string(elbow_high - elbow_low));
  RecordProperty("energy_error_relative", std::to_string(worst_energy / energy0));
  RecordProperty("angular_momentum_error_relative",
                 std::to_string(worst_angular / angular0.norm()));
}

// The Simulation with free flight: the robot in the air is flown analytically (every step), and
// falls as Bullet lets it fall.
TEST(FreeFlightTest, SimulationFliesAFreeFallAnalyticallyAsBulletDoes) {
  WorldDescription world = EmptyWorld();
  world.start_pose = MakePose({0.0, 0.0, 2.5});
  Simulation analytic(world, FreeFlight(), kHalfPi, 0.0);
  Simulation bullet(world, Bullet(), kHalfPi, 0.0);
  analytic.Advance(0.5);
  bullet.Advance(0.5);
  EXPECT_EQ(analytic.free_flight_steps(), analytic.step_count());
  EXPECT_EQ(bullet.free_flight_steps(), 0);
  const double n = static_cast<double>(analytic.step_count());
  EXPECT_NEAR(analytic.QuadrotorState().pose.translation().z(),
              2.5 - 9.81 * kStep * kStep * n * (n + 1) / 2, 1e-9);
  EXPECT_NEAR(
      (analytic.QuadrotorState().pose.translation() - bullet.QuadrotorState().pose.translation())
          .norm(),
      0.0, 1e-6);
  EXPECT_NEAR(analytic.QuadrotorAcceleration().z(), -9.81, 1e-9);
  EXPECT_NEAR(analytic.JointState().shoulder, bullet.JointState().shoulder, 1e-5);
}

TEST(FreeFlightTest, SimulationDrivesAJointAtItsSpeedLimitAnalytically) {
  WorldDescription world = EmptyWorld();
  world.start_pose = MakePose({0.0, 0.0, 1.5});
  Simulation sim(world, FreeFlight(), 0.0, 0.0);
  HoldController hold;
  sim.SetJointVelocities(2.0, -2.0);  // clamped to 0.7 rad/s
  hold.Hold(sim, {0.0, 0.0, 1.5}, 0.5);
  const ArmState arm = sim.JointState();
  EXPECT_EQ(sim.free_flight_steps(), sim.step_count());
  EXPECT_NEAR(arm.shoulder_rate, 0.7, 1e-9);
  EXPECT_NEAR(arm.elbow_rate, -0.7, 1e-9);
  // The first steps are torque-limited (0.7 rad/s in one step needs more than 2.5 N m).
  EXPECT_NEAR(arm.shoulder, 0.35, 5e-3);
  EXPECT_NEAR(arm.elbow, -0.35, 5e-3);
  // Bullet's own tracks the same within its solver's residual.
  Simulation bullet(world, Bullet(), 0.0, 0.0);
  HoldController hold_bullet;
  bullet.SetJointVelocities(2.0, -2.0);
  hold_bullet.Hold(bullet, {0.0, 0.0, 1.5}, 0.5);
  EXPECT_NEAR(bullet.JointState().shoulder, arm.shoulder, 0.02);
  EXPECT_NEAR(bullet.JointState().elbow, arm.elbow, 0.02);
  EXPECT_NEAR((bullet.EndEffectorPose().translation() - sim.EndEffectorPose().translation()).norm(),
              0.0, 5e-3);
}

// Take-off from the floor (Bullet: the robot stands on it), flight (analytic), the descent to 8 cm
// over the floor (Bullet again: within the margin), with the arm moving throughout: the handovers
// are continuous, the whole flight stays within a millimetre of Bullet's, and two runs are
// identical bit for bit.
struct Flight {
  std::vector<Eigen::Vector3d> position;
  std::vector<double> shoulder;
  std::vector<bool> analytic;
  std::uint64_t hash = 0;
  std::int64_t free_flight_steps = 0;
  bool crashed = false;
};

Flight FlyUpAndDown(bool free_flight) {
  WorldDescription world = EmptyWorld();
  SimulationConfig config;
  config.free_flight = free_flight;
  Simulation sim(world, config, -0.5, 0.0);  // the arm raised clear of the floor
  HoldController hold;
  Flight flight;
  const Eigen::Vector3d start = sim.QuadrotorState().pose.translation();
  auto fly = [&](const Eigen::Vector3d& target, double seconds) {
    const Eigen::Vector3d from = sim.QuadrotorState().pose.translation();
    const int steps = static_cast<int>(seconds / sim.time_step());
    for (int i = 1; i <= steps; ++i) {
      if (i % 700 == 0) sim.SetJointTargets(-0.5 + 0.3 * ((i / 700) % 2), 0.0);
      const Eigen::Vector3d point = from + (target - from) * std::min(1.0, 1.3 * i / steps);
      hold.Apply(sim, point, (target - from) / seconds);
      const std::int64_t before = sim.free_flight_steps();
      sim.Step();
      flight.position.push_back(sim.QuadrotorState().pose.translation());
      flight.shoulder.push_back(sim.JointState().shoulder);
      flight.analytic.push_back(sim.free_flight_steps() > before);
    }
  };
  fly(start + Eigen::Vector3d(0.3, 0.0, 1.0), 3.0);
  // Down to 8 cm over the floor: within the margin, short of touching it (a contact would make
  // the two runs differ by the contact's sensitivity, not the handover's).
  fly(start + Eigen::Vector3d(0.0, 0.0, 0.08), 3.0);
  flight.hash = sim.StateHash();
  flight.free_flight_steps = sim.free_flight_steps();
  flight.crashed = sim.Crash().crashed;
  return flight;
}

TEST(FreeFlightTest, HandoversBetweenBulletAndFreeFlightAreContinuousAndDeterministic) {
  const Flight bullet = FlyUpAndDown(false);
  const Flight analytic = FlyUpAndDown(true);
  ASSERT_EQ(bullet.position.size(), analytic.position.size());
  EXPECT_FALSE(analytic.crashed);
  EXPECT_FALSE(bullet.crashed);
  // Bullet on the floor, analytic in the air, Bullet again for the landing.
  int handovers = 0;
  for (std::size_t i = 1; i < analytic.analytic.size(); ++i) {
    if (analytic.analytic[i] != analytic.analytic[i - 1]) ++handovers;
  }
  EXPECT_FALSE(analytic.analytic.front());
  EXPECT_FALSE(analytic.analytic.back());
  EXPECT_GE(handovers, 2);
  EXPECT_GT(analytic.free_flight_steps, 3000);
  double worst = 0.0, worst_jump = 0.0, worst_joint = 0.0;
  for (std::size_t i = 0; i < analytic.position.size(); ++i) {
    worst = std::max(worst, (analytic.position[i] - bullet.position[i]).norm());
    worst_joint = std::max(worst_joint, std::abs(analytic.shoulder[i] - bullet.shoulder[i]));
    const bool handover = i >= 2 && (analytic.analytic[i] != analytic.analytic[i - 1] ||
                                     analytic.analytic[i - 1] != analytic.analytic[i - 2]);
    if (handover) {
      // No jump at a handover: the step's displacement differs from the previous step's by an
      // acceleration's dt^2, as in any step.
      const Eigen::Vector3d d1 = analytic.position[i] - analytic.position[i - 1];
      const Eigen::Vector3d d0 = analytic.position[i - 1] - analytic.position[i - 2];
      worst_jump = std::max(worst_jump, (d1 - d0).norm());
    }
  }
  RecordProperty("position_error_m", std::to_string(worst));
  RecordProperty("joint_error_rad", std::to_string(worst_joint));
  RecordProperty("worst_second_difference_m", std::to_string(worst_jump));
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worst_joint, 5e-3);
  EXPECT_LT(worst_jump, 1e-4);  // 100 m/s^2 x dt^2
  const Flight again = FlyUpAndDown(true);
  EXPECT_EQ(again.hash, analytic.hash);
  EXPECT_EQ(again.position, analytic.position);
}

// Near the shelf and the packages Bullet steps; far from them free flight resumes.
TEST(FreeFlightTest, BulletStepsNearTheTableAndFreeFlightResumesAwayFromIt) {
  const WorldDescription world = IdealWarehouse();
  Simulation sim(world, FreeFlight(), 0.0, 0.0);
  HoldController hold;
  hold.FlyTo(sim, {-1.0, 0.0, 1.0}, 0.8, 2.5);  // packages asleep after ~2 s
  const std::int64_t before = sim.free_flight_steps();
  hold.Hold(sim, {-1.0, 0.0, 1.0}, 0.5);
  EXPECT_EQ(sim.free_flight_steps() - before, 500);
  // Teleport the gripper next to package 0's plate: Bullet's turn.
  const Package& package = world.packages[0];
  const Eigen::Isometry3d plate = package.pose * package.plate_in_package;
  const ArmPoint effector = EndEffectorInBody(world.robot, 0.0, 0.0);
  const Eigen::Vector3d near =
      plate.translation() + plate.linear().col(2) * 0.03 - effector.position;
  BodyState teleport;  // at rest
  teleport.pose = MakePose(near);
  sim.SetQuadrotorState(teleport);
  hold.Reset();
  const std::int64_t near_before = sim.free_flight_steps();
  for (int i = 0; i < 100; ++i) {
    hold.Apply(sim, near);
    sim.Step();
  }
  EXPECT_EQ(sim.free_flight_steps(), near_before);
}

// An OctoMap is one compound body whose bounding box spans all its cells: the test looks at the
// cells, so the robot flies analytically between two voxel blocks and Bullet steps beside one.
TEST(FreeFlightTest, BetweenOctomapCellsTheRobotFliesAnalyticallyAndBesideThemBulletSteps) {
  WorldDescription world = EmptyWorld();
  world.start_pose = MakePose({0.0, 0.0, 1.0});
  const std::vector<StaticObject> blocks = {
      {"east", Shape::Box({0.4, 0.4, 0.4}), MakePose({2.0, 0.0, 1.0}), 0.8},
      {"west", Shape::Box({0.4, 0.4, 0.4}), MakePose({-2.0, 0.0, 1.0}), 0.8}};
  const std::shared_ptr<const octomap::OcTree> tree = BuildOctree(blocks, 0.05);
  Simulation sim(world, tree, FreeFlight(), 0.0, 0.0);
  HoldController hold;
  hold.Hold(sim, {0.0, 0.0, 1.0}, 0.3);
  EXPECT_EQ(sim.free_flight_steps(), sim.step_count());
  BodyState beside;  // at rest, the body's side 10 cm from the east block
  beside.pose = MakePose({1.4, 0.0, 1.0});
  sim.SetQuadrotorState(beside);
  hold.Reset();
  const std::int64_t before = sim.free_flight_steps();
  hold.Hold(sim, {1.4, 0.0, 1.0}, 0.1);
  EXPECT_EQ(sim.free_flight_steps(), before);
}

// A carried package under a magnet is flown by Bullet by default, analytically with
// SimulationConfig::free_flight_carries. The magnet's demand is the same wrench in both engines
// (MagnetLoadTest.*, tests/world/magnet_load_test.cc; until the third session Bullet's was a stale
// face contact's share of it), but the handover into free flight turns Bullet's joint lag behind
// the servo rates into a one-step impulse on the package (docs/performance.md, third session).
void CarryAgainstTheGripperFace(bool free_flight_carries) {
  const WorldDescription world = IdealWarehouse();
  SimulationConfig config = FreeFlight();
  config.free_flight_carries = free_flight_carries;
  Simulation sim(world, config, 0.0, 0.0);
  HoldController hold;
  hold.FlyTo(sim, {-1.0, 0.0, 1.2}, 0.8, 2.5);  // Bullet near the floor, then flying
  const std::int64_t flying = sim.free_flight_steps();
  EXPECT_GT(flying, 1000);
  // Package 0's plate flush on the gripper face (the plate's normal against the face's).
  const Eigen::Isometry3d effector = sim.EndEffectorPose();
  Eigen::Isometry3d plate = effector;
  plate.linear() =
      effector.linear() * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX());
  sim.SetPackagePose(0, plate * world.packages[0].plate_in_package.inverse());
  sim.SetMagnetHoldingForce(1000.0);  // never pulls off
  sim.SetGripperEngaged(true);
  hold.Hold(sim, {-1.0, 0.0, 1.2}, 0.3);
  hold.Hold(sim, {-1.0, 0.0, 1.7}, 1.0);
  ASSERT_EQ(sim.Gripper().attached_package, 0);
  EXPECT_GT(sim.Magnet().demand, 1.0);
  EXPECT_FALSE(sim.Crash().crashed);
  if (free_flight_carries) {
    // The 1.3 s after the grasp (the hold, the 0.5 m climb): all but the grasp's steps analytic.
    EXPECT_GT(sim.free_flight_steps() - flying, 1200);
  } else {
    EXPECT_EQ(sim.free_flight_steps(), flying);
  }
}

TEST(FreeFlightTest, ACarriedPackageAgainstTheGripperFaceIsFlownByBullet) {
  CarryAgainstTheGripperFace(/*free_flight_carries=*/false);
}

TEST(FreeFlightTest, WithFreeFlightCarriesTheCarryIsFlownAnalytically) {
  CarryAgainstTheGripperFace(/*free_flight_carries=*/true);
}

}  // namespace
}  // namespace sortie::world
