// The magnet's load (world/plant.h, MagnetConfig): its demand is computed from the whole wrench
// the gripper applies to the carried package, the same physical quantity in Bullet (the grip
// constraint's feedback, with no face contact left beside it) and in analytic free flight (the
// payload's Newton-Euler wrench). Real Bullet, the shipped warehouse, package 0 (0.12 kg) grasped
// with its plate pressed against the gripper face, as the missions' grasps do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "tests/world/world_test_helpers.h"
#include "world/simulation.h"

namespace sortie::world {
namespace {

using testing::HoldController;
using testing::IdealWarehouse;

WorldDescription MagnetWarehouse() {
  WorldDescription world = IdealWarehouse();
  world.plant.magnet.enabled = true;
  world.plant.magnet.holding_force_n = 1000.0;  // never pulls off: the test reads the demand
  return world;
}

// The robot's start: the gripper face on package 0's plate (gap 0: touching it).
Eigen::Vector3d GraspPoint(const WorldDescription& world) {
  const Package& package = world.packages[0];
  const Eigen::Isometry3d plate = package.pose * package.plate_in_package;
  return plate.translation() - EndEffectorInBody(world.robot, 0.0, 0.0).position;
}

bool GripperTouchesPackage(const Simulation& sim, int index) {
  for (const Contact& contact : sim.Contacts()) {
    if ((contact.kind_a == BodyKind::kForearm && contact.kind_b == BodyKind::kPackage &&
         contact.index_b == index) ||
        (contact.kind_b == BodyKind::kForearm && contact.kind_a == BodyKind::kPackage &&
         contact.index_a == index)) {
      return true;
    }
  }
  return false;
}

// The demand formula of MagnetConfig for a wrench (force, torque about the package's centre of
// mass) on the package at `pose`.
double Demand(const WorldDescription& world, const Eigen::Isometry3d& pose,
              const Eigen::Vector3d& force, const Eigen::Vector3d& torque_com) {
  const Package& package = world.packages[0];
  const Eigen::Isometry3d plate = pose * package.plate_in_package;
  const Eigen::Vector3d n = plate.linear().col(2);
  const Eigen::Vector3d torque =
      torque_com + (pose.translation() - plate.translation()).cross(force);
  const double pull = std::max(0.0, force.dot(n));
  const double shear = (force - force.dot(n) * n).norm();
  const double prying = (torque - torque.dot(n) * n).norm();
  return pull + prying / (0.5 * package.plate_size) + shear / world.plant.magnet.shear_friction;
}

// Grasps package 0, lifts it off the table and flies it to the middle of the room (where free
// flight may fly the carry), then holds for `settle` s.
struct Carry {
  // solver_iterations: Bullet's (0: SimulationConfig's default, 20).
  explicit Carry(bool free_flight, int solver_iterations = 0)
      : world(MagnetWarehouse()),
        grasp(GraspPoint(world)),
        away(grasp + Eigen::Vector3d(-0.9, 0.0, 0.5)) {
    world.start_pose = MakePose(grasp);
    SimulationConfig config;
    config.free_flight = free_flight;
    config.free_flight_carries = free_flight;
    if (solver_iterations > 0) config.solver_iterations = solver_iterations;
    sim = std::make_unique<Simulation>(world, config, 0.0, 0.0);
    hold.Hold(*sim, grasp, 0.3);
    touching_before_grasp = GripperTouchesPackage(*sim, 0);
    sim->SetGripperEngaged(true);
    hold.Hold(*sim, grasp, 0.01);
    const Eigen::Vector3d lifted = grasp + Eigen::Vector3d(-0.1, 0.0, 0.2);
    hold.FlyTo(*sim, lifted, 0.5, 0.5);
    hold.FlyTo(*sim, away, 0.5, 2.0);
  }
  WorldDescription world;
  Eigen::Vector3d grasp, away;
  std::unique_ptr<Simulation> sim;
  HoldController hold;
  bool touching_before_grasp = false;
};

// The defect this guards: addConstraint(grip, true) disables the pair's collision, but the
// manifold the face and the plate had before the grasp stayed in the pair cache, never refreshed
// and still solved: a phantom contact at its old world point (measured: the constraint's share of
// the demand 13.6 N in a hover whose load is 6.5 N).
TEST(MagnetLoadTest, NoContactRemainsBetweenTheGripperAndTheCarriedPlate) {
  Carry carry(/*free_flight=*/false);
  EXPECT_TRUE(carry.touching_before_grasp) << "the scenario presses the plate on the face";
  ASSERT_EQ(carry.sim->Gripper().attached_package, 0);
  EXPECT_FALSE(GripperTouchesPackage(*carry.sim, 0));
}

// In a steady hover the gripper carries the package's weight m g (and no moment about its centre
// of mass): the demand is the formula for that wrench at the package's pose, within the solver's
// tolerance (measured: 6.4763 N against 6.4687 N, 0.12 %).
TEST(MagnetLoadTest, SteadyHoverDemandIsTheWeightWithItsPrying) {
  Carry carry(/*free_flight=*/false);
  ASSERT_EQ(carry.sim->Gripper().attached_package, 0);
  const BodyState package = carry.sim->PackageState(0);
  const Eigen::Vector3d weight(0.0, 0.0, carry.world.packages[0].mass * carry.world.gravity);
  const double expected = Demand(carry.world, package.pose, weight, Eigen::Vector3d::Zero());
  // The plate is vertical: shear m g / 0.4 = 2.94 N and the prying moment dominate.
  EXPECT_GT(expected, 5.0);
  EXPECT_NEAR(carry.sim->Magnet().demand, expected, 0.005 * expected);
  std::printf("demand %.4f N, the weight's %.4f N\n", carry.sim->Magnet().demand, expected);
}

// Flown by Bullet and analytically, the same carry loads the magnet alike: in the steady hover,
// and through a sideways start (the setpoint's velocity jumps to 1 m/s) step by step against
// Bullet with a converged solver (200 iterations). Bullet's default 20 iterations do not converge
// the arm's hinges and the grip within a step: through the start its demand rings (measured
// 5.2-9.7 N within 40 ms, against 6.5-9.1 N converged and analytic), so against it the test
// compares the steady hover and the carry once the ringing has died (after 60 ms).
TEST(MagnetLoadTest, BulletAndFreeFlightDemandsAgreeInASteadyAndAnAcceleratingCarry) {
  Carry bullet(/*free_flight=*/false);
  Carry converged(/*free_flight=*/false, /*solver_iterations=*/200);
  Carry analytic(/*free_flight=*/true);
  for (const Carry* carry : {&bullet, &converged, &analytic}) {
    ASSERT_EQ(carry->sim->Gripper().attached_package, 0);
  }
  // Steady hover (measured: 6.4763 N, 6.4709 N converged, 6.4691 N analytic).
  const double steady = analytic.sim->Magnet().demand;
  std::printf("steady: Bullet %.4f N, converged %.4f N, analytic %.4f N\n",
              bullet.sim->Magnet().demand, converged.sim->Magnet().demand, steady);
  EXPECT_NEAR(bullet.sim->Magnet().demand, steady, 0.005 * steady);
  EXPECT_NEAR(converged.sim->Magnet().demand, steady, 0.005 * steady);

  const std::int64_t flown_before = analytic.sim->free_flight_steps();
  const Eigen::Vector3d velocity(0.0, 1.0, 0.0);
  double lowest = steady, highest = steady;
  double default_lowest = steady, default_highest = steady;
  double first_step = 0.0, converged_after = 0.0, default_after = 0.0;
  const int steps = 200;
  for (int i = 1; i <= steps; ++i) {
    const Eigen::Vector3d point = analytic.away + velocity * (i * analytic.sim->time_step());
    for (Carry* carry : {&bullet, &converged, &analytic}) {
      carry->hold.Apply(*carry->sim, point, velocity);
      carry->sim->Step();
    }
    const double demand = analytic.sim->Magnet().demand;
    lowest = std::min(lowest, demand);
    highest = std::max(highest, demand);
    default_lowest = std::min(default_lowest, bullet.sim->Magnet().demand);
    default_highest = std::max(default_highest, bullet.sim->Magnet().demand);
    const double to_converged = std::abs(converged.sim->Magnet().demand - demand);
    if (i == 1) first_step = to_converged;
    if (i > 1) converged_after = std::max(converged_after, to_converged);
    if (i > 60)
      default_after = std::max(default_after, std::abs(bullet.sim->Magnet().demand - demand));
  }
  EXPECT_EQ(analytic.sim->free_flight_steps() - flown_before, steps) << "flown analytically";
  EXPECT_GT(highest - lowest, 2.0) << "the start loads the magnet";
  // Measured: 0.323 N in the step of the jump, 0.023 N after it, 0.156 N against 20 iterations
  // after 60 ms (the courses part by then: the trajectories differ by the solvers' errors).
  EXPECT_LT(first_step, 0.4);
  EXPECT_LT(converged_after, 0.1);
  EXPECT_LT(default_after, 0.25);
  std::printf(
      "steady %.4f, range [%.3f, %.3f]; against converged: %.4f N, then %.4f N; "
      "against 20 iterations after 60 ms: %.4f N (its range [%.3f, %.3f])\n",
      steady, lowest, highest, first_step, converged_after, default_after, default_lowest,
      default_highest);
}

}  // namespace
}  // namespace sortie::world
