// The analytic line of sight (world/ray_cast.h, Simulation::LineOfSight) against Bullet's ray
// test (Simulation::LineOfSightByRay), the reference it replaces: on seeded camera-like segments
// from flight positions to the markers, segments through the shelf's boards, along the table's
// edges, through the packages (upright and tilted), past the arm, through the OctoMap's cells of
// the cluttered world, and over a flown pick-and-place path at the camera's frame rate. The
// outcome must be the ray's on every segment; the tests print how many were decided analytically
// and how many fell back to the ray (a graze within kSightBand, a start inside a solid).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/world/world_test_helpers.h"
#include "world/ray_cast.h"
#include "world/simulation.h"

namespace sortie::world {
namespace {

using testing::WorldsDir;

struct Tally {
  int segments = 0, blocked = 0, disagreements = 0;
  std::string first_disagreement;
};

// Compares the analytic decision with the ray's on from -> target.
void Compare(const Simulation& sim, const Eigen::Vector3d& from, const Eigen::Vector3d& target,
             Tally& tally) {
  const bool analytic = sim.LineOfSight(from, target);
  const bool by_ray = sim.LineOfSightByRay(from, target);
  ++tally.segments;
  if (!by_ray) ++tally.blocked;
  if (analytic != by_ray) {
    if (tally.disagreements++ == 0) {
      std::ostringstream where;
      where.precision(17);
      const RayHit hit = sim.RayCast(from, target);
      where << "from " << from.transpose() << " to " << target.transpose() << ": analytic "
            << analytic << ", ray " << by_ray << " (hit " << hit.hit << " kind "
            << static_cast<int>(hit.kind) << " index " << hit.index << " at "
            << hit.point.transpose() << ")";
      tally.first_disagreement = where.str();
    }
  }
}

// `analytic_share`: the least share of the segments decided analytically (measured, rounded
// down: the rest lie near the arm, the pillar or a tilted package, or start inside a solid).
void Report(const std::string& name, const Simulation& sim, const Tally& tally,
            double analytic_share) {
  const LineOfSightCounts counts = sim.line_of_sight_counts();
  std::cout << name << ": " << tally.segments << " segments, " << tally.blocked << " blocked, "
            << counts.analytic << " decided analytically, " << counts.by_ray << " by the ray, "
            << tally.disagreements << " disagreements\n";
  EXPECT_EQ(tally.disagreements, 0) << tally.first_disagreement;
  EXPECT_GE(static_cast<double>(counts.analytic),
            analytic_share * static_cast<double>(counts.analytic + counts.by_ray));
}

std::vector<Eigen::Vector3d> MarkerPositions(const Simulation& sim) {
  std::vector<Eigen::Vector3d> markers;
  const WorldDescription& world = sim.world();
  for (const Package& package : world.packages) {
    markers.push_back(sim.MarkerPose(package.marker_id)->translation());
  }
  for (const Slot& slot : world.slots) {
    if (slot.marker) markers.push_back(slot.marker->pose.translation());
  }
  for (const Marker& marker : world.markers) markers.push_back(marker.pose.translation());
  return markers;
}

Eigen::Vector3d UniformIn(std::mt19937_64& rng, const Eigen::Vector3d& low,
                          const Eigen::Vector3d& high) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  return low + (high - low).cwiseProduct(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
}

// Segments from seeded points in `from_low`..`from_high` to seeded points in `to_low`..`to_high`.
void Segments(const Simulation& sim, std::mt19937_64& rng, const Eigen::Vector3d& from_low,
              const Eigen::Vector3d& from_high, const Eigen::Vector3d& to_low,
              const Eigen::Vector3d& to_high, int count, Tally& tally) {
  for (int i = 0; i < count; ++i) {
    Compare(sim, UniformIn(rng, from_low, from_high), UniformIn(rng, to_low, to_high), tally);
  }
}

TEST(LineOfSightTest, InTheWarehouseTheAnalyticDecisionIsTheRays) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "warehouse.toml");
  std::mt19937_64 rng(22);
  Tally tally;
  // Flight positions with the arm folded and stretched; the robot is teleported, its arm moves
  // with it.
  for (const auto& [shoulder, elbow] : {std::pair{0.0, 0.0}, std::pair{1.2, -0.6}}) {
    Simulation sim(world, {}, shoulder, elbow);
    for (int k = 0; k < 150; ++k) {
      BodyState state;
      state.pose.translation() = UniformIn(rng, {-2.6, -2.6, 0.4}, {1.4, 2.6, 2.3});
      state.pose.linear() =
          Eigen::AngleAxisd(std::uniform_real_distribution<double>(-3.1, 3.1)(rng),
                            Eigen::Vector3d::UnitZ())
              .toRotationMatrix();
      sim.SetQuadrotorState(state);
      sim.Step();  // Bullet's broadphase sees a teleported body after a step
      const Eigen::Vector3d camera = state.pose * world.robot.camera_in_body.translation();
      // Every marker, and the points behind and in front of each.
      for (const Eigen::Vector3d& marker : MarkerPositions(sim)) {
        Compare(sim, camera, marker, tally);
        const Eigen::Vector3d along = (marker - camera).normalized();
        Compare(sim, camera, marker + 0.05 * along, tally);
        Compare(sim, camera, marker - 0.05 * along, tally);
      }
      // Past the robot's own arm: from around the body to below the end effector.
      const Eigen::Vector3d effector = sim.EndEffectorPose().translation();
      for (int j = 0; j < 10; ++j) {
        Compare(sim, camera + UniformIn(rng, {-0.3, -0.3, -0.1}, {0.3, 0.3, 0.3}),
                effector + UniformIn(rng, {-0.1, -0.1, -0.4}, {0.1, 0.1, -0.02}), tally);
      }
    }
    Report("warehouse, arm (" + std::to_string(shoulder) + ", " + std::to_string(elbow) + ")", sim,
           tally, 0.7);
  }
  Simulation sim(world);
  // Through the shelf's boards and sides, at its slot markers from everywhere in front.
  Segments(sim, rng, {-1.0, -1.0, 0.3}, {1.5, 2.8, 2.4}, {1.6, 0.9, 0.5}, {2.1, 2.1, 1.9}, 3000,
           tally);
  // Across the table's top and its edges, from above and beside.
  Segments(sim, rng, {0.3, -2.5, 0.6}, {2.2, 0.2, 1.8}, {0.85, -1.95, 0.65}, {1.75, -0.45, 0.8},
           3000, tally);
  // The crate and the pillar.
  Segments(sim, rng, {-2.8, -2.8, 0.1}, {2.8, 2.8, 2.8}, {-2.2, -2.0, 0.0}, {-1.4, -1.2, 0.6}, 1500,
           tally);
  Segments(sim, rng, {-2.8, -2.8, 0.1}, {2.8, 2.8, 2.8}, {-0.6, 1.2, 0.0}, {0.2, 2.0, 3.0}, 1500,
           tally);
  // Anywhere to anywhere in the room.
  Segments(sim, rng, {-3.1, -3.1, 0.02}, {3.1, 3.1, 2.95}, {-3.1, -3.1, 0.02}, {3.1, 3.1, 2.95},
           3000, tally);
  Report("warehouse, static segments", sim, tally, 0.9);
}

TEST(LineOfSightTest, ThroughTiltedPackagesTheAnalyticDecisionIsTheRays) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "warehouse.toml");
  Simulation sim(world);
  std::mt19937_64 rng(7);
  testing::TiltPackages(sim, rng, 0.1);  // lifted off the table, so that it is free to tilt
  sim.Step();                            // Bullet's broadphase sees a teleported body after a step
  Tally tally;
  for (int i = 0; i < sim.package_count(); ++i) {
    const Eigen::Vector3d c = sim.PackageState(i).pose.translation();
    const Eigen::Vector3d box = Eigen::Vector3d::Constant(0.15);
    Segments(sim, rng, c + Eigen::Vector3d(-2.0, -1.0, 0.2), c + Eigen::Vector3d(-0.3, 1.0, 1.2),
             c - box, c + box, 1500, tally);
    Compare(sim, c + Eigen::Vector3d(-1.0, 0.0, 0.5),
            sim.MarkerPose(world.packages[i].marker_id)->translation(), tally);
  }
  Report("tilted packages", sim, tally, 0.1);
}

TEST(LineOfSightTest, ThroughTheClutteredWorldsOctomapTheAnalyticDecisionIsTheRays) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "cluttered.toml");
  const Simulation sim(world);
  std::mt19937_64 rng(5);
  Tally tally;
  Segments(sim, rng, {-3.0, -3.0, 0.1}, {3.0, 3.0, 2.9}, {-3.0, -3.0, 0.1}, {3.0, 3.0, 2.9}, 4000,
           tally);
  Segments(sim, rng, {-1.0, -1.0, 0.8}, {1.0, 1.0, 2.0}, {-3.0, -3.0, 0.0}, {3.0, 3.0, 1.5}, 2000,
           tally);
  for (const Eigen::Vector3d& marker : MarkerPositions(sim)) {
    Segments(sim, rng, {-2.5, -2.5, 0.4}, {2.5, 2.5, 2.4}, marker, marker, 200, tally);
  }
  Report("cluttered", sim, tally, 0.99);
}

// A trial's worth of camera segments: the robot flies the pick-and-place path (take-off, to the
// package on the table, down to it, to the shelf's slot) with its arm moving, and every 1/30 s
// the camera looks at every marker.
TEST(LineOfSightTest, OverAFlownPickAndPlacePathTheAnalyticDecisionIsTheRays) {
  WorldDescription world = testing::IdealWarehouse();
  Simulation sim(world);
  testing::HoldController hold;
  Tally tally;
  const Eigen::Vector3d waypoints[] = {{-1.0, 0.0, 1.2}, {0.3, -1.4, 1.6}, {0.5, -1.2, 1.45},
                                       {0.6, 0.3, 1.5},  {1.0, 1.3, 1.6},  {0.9, 1.7, 2.0}};
  int frame = 0;
  for (const Eigen::Vector3d& target : waypoints) {
    const Eigen::Vector3d start = sim.QuadrotorState().pose.translation();
    const int steps = static_cast<int>((target - start).norm() / 0.5 / sim.time_step()) + 1500;
    for (int i = 1; i <= steps; ++i) {
      const double s = std::min(1.0, double(i) / (steps - 1500));
      hold.Apply(sim, start + s * (target - start));
      sim.SetJointTargets(0.6 * std::sin(1e-3 * i), -0.4 + 0.4 * std::cos(7e-4 * i));
      sim.Step();
      if (i % 33 != 0) continue;
      ++frame;
      const Eigen::Vector3d camera =
          (sim.QuadrotorState().pose * world.robot.camera_in_body).translation();
      for (const Eigen::Vector3d& marker : MarkerPositions(sim))
        Compare(sim, camera, marker, tally);
    }
  }
  ASSERT_FALSE(sim.Crash().crashed)
      << "at " << sim.Crash().time << " s, robot body " << static_cast<int>(sim.Crash().robot_body)
      << " on " << static_cast<int>(sim.Crash().other);
  std::cout << frame << " camera frames\n";
  Report("flown path", sim, tally, 0.95);
}

TEST(LineOfSightTest, ASpanIsTheIntervalTheLineSpendsInsideTheSolid) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);
  // Along x through a 0.2 m box at x = 1: inside from 0.9 to 1.1.
  const auto box = BoxLineSpan(pose, Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d::Zero(),
                               Eigen::Vector3d::UnitX());
  ASSERT_TRUE(box);
  EXPECT_NEAR(box->enter, 0.9, 1e-15);
  EXPECT_NEAR(box->exit, 1.1, 1e-15);
  EXPECT_FALSE(BoxLineSpan(pose, Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.0, 0.25, 0.0),
                           Eigen::Vector3d::UnitX()));
  // A cylinder (axis z, radius 0.1, half length 0.3) crossed along x at y = 0.06: the chord
  // half 0.08.
  const auto cylinder =
      CylinderLineSpan(pose, 0.1, 0.3, Eigen::Vector3d(0.0, 0.06, 0.0), Eigen::Vector3d::UnitX());
  ASSERT_TRUE(cylinder);
  EXPECT_NEAR(cylinder->enter, 0.92, 1e-12);
  EXPECT_NEAR(cylinder->exit, 1.08, 1e-12);
  // A capsule crossed along its axis: the caps add the radius at both ends.
  const auto capsule =
      CapsuleLineSpan(pose, 0.1, 0.3, Eigen::Vector3d(1.0, 0.0, -2.0), Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(capsule);
  EXPECT_NEAR(capsule->enter, 2.0 - 0.4, 1e-12);
  EXPECT_NEAR(capsule->exit, 2.0 + 0.4, 1e-12);
  // Across it beside the axis, in a cap: the sphere's chord.
  const auto cap =
      CapsuleLineSpan(pose, 0.1, 0.3, Eigen::Vector3d(0.0, 0.0, 0.36), Eigen::Vector3d::UnitX());
  ASSERT_TRUE(cap);
  EXPECT_NEAR(cap->enter, 0.92, 1e-12);
  EXPECT_NEAR(cap->exit, 1.08, 1e-12);
}

TEST(LineOfSightTest, AGrazeOrAStartInsideASolidIsLeftToTheRay) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "warehouse.toml");
  const Simulation sim(world);
  // Along the table's top face (z = 0.75), within the band: unsure, cast.
  const Eigen::Vector3d over_top_from(0.5, -1.2, 0.75 + 1e-6), over_top_to(2.2, -1.2, 0.75 + 1e-6);
  EXPECT_EQ(sim.LineOfSight(over_top_from, over_top_to),
            sim.LineOfSightByRay(over_top_from, over_top_to));
  EXPECT_EQ(sim.line_of_sight_counts().by_ray, 1);
  // From inside the crate (Bullet's cast skips a shape it starts in).
  const Eigen::Vector3d in_crate(-1.8, -1.6, 0.25), outside(0.0, 0.0, 1.0);
  EXPECT_EQ(sim.LineOfSight(in_crate, outside), sim.LineOfSightByRay(in_crate, outside));
  EXPECT_EQ(sim.line_of_sight_counts().by_ray, 2);
  // Clearly through the table: decided analytically.
  EXPECT_FALSE(sim.LineOfSight({1.3, -1.2, 1.5}, {1.3, -1.2, 0.2}));
  EXPECT_TRUE(sim.LineOfSight({1.3, -1.2, 1.5}, {1.3, -1.2, 0.9}));
  const LineOfSightCounts counts = sim.line_of_sight_counts();
  EXPECT_EQ(counts.analytic, 2);
  EXPECT_EQ(counts.by_ray, 2);
}

}  // namespace
}  // namespace sortie::world
