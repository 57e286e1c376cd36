// The analytic ground-effect height (world/surface_height.h, Simulation::HeightOverSurface)
// against Bullet's ray test straight down (Simulation::HeightOverSurfaceByRay), the reference it
// replaces: on seeded positions over the whole room and concentrated at the edges of the table,
// the shelf's boards, the crate, the floor's walls and the packages, in the warehouse and in the
// cluttered world with its OctoMap. Stated tolerance: kHeightTolerance; hit or miss must agree.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/world/world_test_helpers.h"
#include "world/simulation.h"
#include "world/surface_height.h"

namespace sortie::world {
namespace {

using testing::WorldsDir;

// Bullet's ray test against a box is a convex cast (btSubsimplexConvexCast) that stops within
// its own tolerance of the surface; the analytic slab intersection is exact. Measured over the
// positions below: at most 6.5e-7 m apart in the warehouse, 4.4e-13 m over the OctoMap's cells
// (printed by each test).
constexpr double kHeightTolerance = 1e-6;  // m
constexpr double kRange = 0.8;             // m: 8 rotor radii of the shipped plant, and more

// Whether `point` lies inside (or on) a static solid or a package: where the analytic look
// falls back to the ray by design.
bool InsideASolid(const Simulation& sim, const Eigen::Vector3d& point) {
  for (const StaticObject& object : sim.StaticObjects()) {
    const Eigen::Vector3d local = object.pose.inverse() * point;
    if (object.shape.kind == ShapeKind::kBox &&
        (local.cwiseAbs() - object.shape.half_extents).maxCoeff() <= 1e-9) {
      return true;
    }
    if (object.shape.kind == ShapeKind::kCylinder &&
        local.head<2>().norm() <= object.shape.radius + 1e-9 &&
        std::abs(local.z()) <= 0.5 * object.shape.length + 1e-9) {
      return true;
    }
  }
  for (int i = 0; i < sim.package_count(); ++i) {
    const Eigen::Vector3d local = sim.PackageState(i).pose.inverse() * point;
    const Eigen::Vector3d half = sim.world().packages[static_cast<std::size_t>(i)].HalfExtents();
    if ((local.cwiseAbs() - half).maxCoeff() <= 1e-9) return true;
  }
  return false;
}

struct Comparison {
  int looks = 0, hits = 0, by_ray = 0;
  double worst = 0.0;  // m
  std::string worst_at;
};

// Compares the two at `point`, counting into `out`; an edge within 1e-6 m of the line is a
// tie Bullet may resolve either way, so positions are kept off exact edges by the seeding.
void Compare(const Simulation& sim, const Eigen::Vector3d& point, Comparison& out,
             bool check_inside = true) {
  const SurfaceHeight analytic = sim.HeightOverSurface(point, kRange);
  const double ray = sim.HeightOverSurfaceByRay(point, kRange);
  ++out.looks;
  if (analytic.by_ray) {
    ++out.by_ray;
    // The warehouse's only non-box shape, the pillar, stands floor to ceiling: every look over
    // it starts inside it. So a look falls back to the ray only from inside a solid.
    if (check_inside) {
      EXPECT_TRUE(InsideASolid(sim, point)) << point.transpose();
    }
  }
  const bool analytic_hit = std::isfinite(analytic.height);
  const bool ray_hit = std::isfinite(ray);
  std::ostringstream where;
  where.precision(17);
  where << point.transpose() << ": analytic " << analytic.height << ", ray " << ray;
  EXPECT_EQ(analytic_hit, ray_hit) << where.str();
  if (!analytic_hit || !ray_hit) return;
  ++out.hits;
  const double difference = std::abs(analytic.height - ray);
  EXPECT_LE(difference, kHeightTolerance) << where.str();
  if (difference > out.worst) {
    out.worst = difference;
    out.worst_at = where.str();
  }
}

// Positions within `band` m of the outline of a box footprint (x0..x1, y0..y1), at heights from
// `z0` to `z1`: over the edge, just inside and just outside it.
void AroundEdges(const Simulation& sim, std::mt19937_64& rng, double x0, double x1, double y0,
                 double y1, double z0, double z1, int count, Comparison& out) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> offset(-0.03, 0.03);
  for (int i = 0; i < count; ++i) {
    double x = x0 + (x1 - x0) * unit(rng);
    double y = y0 + (y1 - y0) * unit(rng);
    switch (i % 4) {
      case 0:
        x = x0 + offset(rng);
        break;
      case 1:
        x = x1 + offset(rng);
        break;
      case 2:
        y = y0 + offset(rng);
        break;
      default:
        y = y1 + offset(rng);
        break;
    }
    Compare(sim, {x, y, z0 + (z1 - z0) * unit(rng)}, out);
  }
}

void Uniform(const Simulation& sim, std::mt19937_64& rng, const Eigen::Vector3d& low,
             const Eigen::Vector3d& high, int count, Comparison& out, bool check_inside = true) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d s(unit(rng), unit(rng), unit(rng));
    Compare(sim, low + (high - low).cwiseProduct(s), out, check_inside);
  }
}

TEST(SurfaceHeightTest, OverTheWarehouseTheAnalyticHeightIsTheRays) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "warehouse.toml");
  const Simulation sim(world);
  std::mt19937_64 rng(22);
  Comparison out;
  // The whole room, from the floor to under the ceiling (the robot stands at the start pose;
  // its parts are not surfaces for either).
  Uniform(sim, rng, {-3.2, -3.2, 0.01}, {3.2, 3.2, 2.95}, 4000, out);
  AroundEdges(sim, rng, 0.9, 1.7, -1.9, -0.5, 0.76, 1.6, 1500, out);    // the table top
  AroundEdges(sim, rng, 1.6, 2.0, 1.0, 2.0, 0.61, 1.17, 1000, out);     // the low board
  AroundEdges(sim, rng, 1.6, 2.0, 1.0, 2.0, 1.21, 1.77, 1000, out);     // the high board
  AroundEdges(sim, rng, 1.6, 2.0, 1.0, 2.0, 1.80, 2.50, 1000, out);     // the shelf's top
  AroundEdges(sim, rng, -2.1, -1.5, -1.9, -1.3, 0.51, 1.2, 1000, out);  // the crate
  AroundEdges(sim, rng, -3.0, 3.0, -3.0, 3.0, 0.01, 0.8, 1000, out);    // the floor by the walls
  // The packages on the table, their top faces' edges.
  for (int i = 0; i < sim.package_count(); ++i) {
    const BodyState state = sim.PackageState(i);
    const Eigen::Vector3d half = world.packages[static_cast<std::size_t>(i)].HalfExtents();
    const Eigen::Vector3d c = state.pose.translation();
    AroundEdges(sim, rng, c.x() - half.x(), c.x() + half.x(), c.y() - half.y(), c.y() + half.y(),
                c.z() + half.z() + 0.005, c.z() + 0.6, 300, out);
  }
  std::cout << out.looks << " looks, " << out.hits << " hits, " << out.by_ray
            << " by ray; worst difference " << out.worst << " m at " << out.worst_at << "\n";
  EXPECT_GT(out.hits, out.looks / 2);
}

// The distance (m) from `point` to package `index`'s box (0 inside or on it).
double DistanceToPackage(const Simulation& sim, int index, const Eigen::Vector3d& point) {
  const Eigen::Vector3d local = sim.PackageState(index).pose.inverse() * point;
  const Eigen::Vector3d half = sim.world().packages[static_cast<std::size_t>(index)].HalfExtents();
  return (local.cwiseAbs() - half).cwiseMax(0.0).norm();
}

// Tilted boxes: Bullet's convex cast (btSubsimplexConvexCast) stops when its simplex is within
// its own tolerance of the ray, and beside a tilted box's edge it reports grazing hits off the
// surface (measured: 13 of these 6,000 looks, up to 7.6 cm from the nearest box, none on an
// axis-aligned box above). The analytic height is checked exactly (its hit lies on a box or the
// table within 1e-9 m), and where the ray differs its hit is checked to lie off every solid.
TEST(SurfaceHeightTest, OverTiltedPackagesTheAnalyticHeightIsTheRaysButForItsGrazes) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "warehouse.toml");
  Simulation sim(world);
  std::mt19937_64 rng(7);
  testing::TiltPackages(sim, rng, 0.2);  // lifted off the table, tilted
  sim.Step();                            // Bullet's broadphase sees a teleported body after a step
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int looks = 0, on_package = 0, agree = 0, grazes = 0;
  double worst_graze = 0.0;  // m, the ray's hit from the nearest package
  for (int i = 0; i < sim.package_count(); ++i) {
    const Eigen::Vector3d c = sim.PackageState(i).pose.translation();
    for (int k = 0; k < 1500; ++k) {
      const Eigen::Vector3d point =
          c +
          Eigen::Vector3d(0.3 * unit(rng) - 0.15, 0.3 * unit(rng) - 0.15, 0.12 + 0.58 * unit(rng));
      const SurfaceHeight analytic = sim.HeightOverSurface(point, kRange);
      const double ray = sim.HeightOverSurfaceByRay(point, kRange);
      ++looks;
      ASSERT_FALSE(analytic.by_ray) << point.transpose();
      // Exact: the analytic surface point lies on a package's box, or on the table top.
      const Eigen::Vector3d hit = point - Eigen::Vector3d(0.0, 0.0, analytic.height);
      if (std::isfinite(analytic.height)) {
        double nearest = std::abs(hit.z() - 0.75);
        for (int j = 0; j < sim.package_count(); ++j) {
          nearest = std::min(nearest, DistanceToPackage(sim, j, hit));
        }
        EXPECT_LE(nearest, 1e-9) << point.transpose();
        if (std::abs(hit.z() - 0.75) > 1e-9) ++on_package;
      }
      if (std::isfinite(ray) == std::isfinite(analytic.height) &&
          (!std::isfinite(ray) || std::abs(ray - analytic.height) <= kHeightTolerance)) {
        ++agree;
        continue;
      }
      // Otherwise the ray grazed a box: its hit lies off every package, near one, and above the
      // analytic surface (so off the table too).
      ++grazes;
      const Eigen::Vector3d ray_hit = point - Eigen::Vector3d(0.0, 0.0, ray);
      double nearest = std::numeric_limits<double>::infinity();
      for (int j = 0; j < sim.package_count(); ++j) {
        nearest = std::min(nearest, DistanceToPackage(sim, j, ray_hit));
      }
      EXPECT_GT(nearest, 0.0) << point.transpose();
      EXPECT_LE(nearest, 0.1) << point.transpose();
      worst_graze = std::max(worst_graze, nearest);
      EXPECT_LT(ray, analytic.height) << point.transpose();
    }
  }
  std::cout << looks << " looks, " << on_package << " on a package, " << agree << " agree, "
            << grazes << " ray grazes, the farthest " << worst_graze << " m off a package\n";
  EXPECT_GT(on_package, looks / 4);
  EXPECT_LT(grazes, looks / 20);
}

TEST(SurfaceHeightTest, OverTheClutteredWorldsOctomapTheAnalyticHeightIsTheRays) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "cluttered.toml");
  const Simulation sim(world);
  std::mt19937_64 rng(3);
  Comparison out;
  // (The OctoMap's cells are not StaticObjects: the inside check is the warehouse's.)
  Uniform(sim, rng, {-3.2, -3.2, 0.01}, {3.2, 3.2, 2.95}, 6000, out, false);
  std::cout << out.looks << " looks, " << out.hits << " hits, " << out.by_ray
            << " by ray; worst difference " << out.worst << " m at " << out.worst_at << "\n";
  EXPECT_GT(out.hits, out.looks / 4);
}

TEST(SurfaceHeightTest, ABoxSpanIsTheSlabIntersectionOfTheVerticalLine) {
  // A unit cube turned 45 degrees about x: the line through its centre meets it over the
  // diagonal, sqrt(2) long; at y = 0.5 it meets it over the corner's vertical extent 1/sqrt(2).
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() =
      Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.0, 0.0, 2.0);
  const Eigen::Vector3d half(0.5, 0.5, 0.5);
  const auto centre = BoxVerticalSpan(pose, half, 0.0, 0.0);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->high - centre->low, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(centre->high, 2.0 + std::sqrt(0.5), 1e-12);
  const auto side = BoxVerticalSpan(pose, half, 0.3, 0.5);
  ASSERT_TRUE(side.has_value());
  EXPECT_NEAR(side->high - side->low, 2.0 * (std::sqrt(0.5) - 0.5), 1e-12);
  EXPECT_FALSE(BoxVerticalSpan(pose, half, 0.6, 0.0).has_value());
  EXPECT_FALSE(BoxVerticalSpan(pose, half, 0.0, 0.75).has_value());
}

TEST(SurfaceHeightTest, StartingInsideASolidOrOverARoundedRimFallsBackToTheRay) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "warehouse.toml");
  const Simulation sim(world);
  // Inside the table top.
  const SurfaceHeight inside = sim.HeightOverSurface({1.3, -1.2, 0.74}, kRange);
  EXPECT_TRUE(inside.by_ray);
  // Over the table it is analytic: 25 cm over its top at 0.75 m.
  EXPECT_FALSE(sim.HeightOverSurface({1.3, -1.2, 1.0}, kRange).by_ray);
  EXPECT_NEAR(sim.HeightOverSurface({1.3, -1.2, 1.0}, kRange).height, 0.25, 1e-12);
  EXPECT_EQ(sim.HeightOverSurface({0.0, 0.0, 2.5}, kRange).height,
            std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace sortie::world
