#include "controllers/visual_servoing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;

// A marker on a shelf, facing −x (its z axis is the outward normal); the goal is 0.6 m in front
// of it, looking at it.
VisualServoingConfig ShelfConfig() {
  VisualServoingConfig config;
  config.goal_in_marker.position = {0.0, 0.0, 0.6};
  // Body x along −marker z (looking at the marker), body z along marker y (up).
  Eigen::Matrix3d body_in_marker;
  body_in_marker.col(0) = -Eigen::Vector3d::UnitZ();
  body_in_marker.col(2) = Eigen::Vector3d::UnitY();
  body_in_marker.col(1) = body_in_marker.col(2).cross(body_in_marker.col(0));
  config.goal_in_marker.orientation = Eigen::Quaterniond(body_in_marker);
  return config;
}

Pose ShelfMarker(const Eigen::Vector3d& position) {
  // Marker z = world −x, marker y = world z, marker x = world −y... any right-handed choice.
  Eigen::Matrix3d marker;
  marker.col(2) = -Eigen::Vector3d::UnitX();
  marker.col(1) = Eigen::Vector3d::UnitZ();
  marker.col(0) = marker.col(1).cross(marker.col(2));
  return {position, Eigen::Quaterniond(marker)};
}

TEST(VisualServoing, GoalIsThePoseRelativeToTheMarkerAndThePlanEndsThere) {
  VisualServoing servoing(ShelfConfig());
  ReferencePoint start;
  start.position = {0.0, 0.0, 1.0};
  servoing.Start(start);
  EXPECT_TRUE(std::isinf(servoing.Duration()));
  EXPECT_TRUE(MatricesNear(servoing.Evaluate(3.0).position, start.position, 0.0));
  ASSERT_TRUE(servoing.UpdateMarker(0.5, ShelfMarker({3.0, 0.5, 1.2})));
  EXPECT_TRUE(MatricesNear(servoing.goal_position(), Eigen::Vector3d(2.4, 0.5, 1.2), 1e-12));
  EXPECT_NEAR(servoing.goal_yaw(), 0.0, 1e-12);  // facing +x, towards the shelf
  const ReferencePoint end = servoing.Evaluate(servoing.Duration());
  EXPECT_TRUE(MatricesNear(end.position, Eigen::Vector3d(2.4, 0.5, 1.2), 1e-9));
  EXPECT_TRUE(MatricesNear(end.velocity, Eigen::Vector3d::Zero(), 1e-9));
  EXPECT_TRUE(MatricesNear(servoing.Evaluate(0.5).position, start.position, 1e-12));
}

TEST(VisualServoing, NoisyMarkerIsFilteredAndDoesNotReplanBelowTheThreshold) {
  VisualServoing servoing(ShelfConfig());
  servoing.Start(ReferencePoint{});
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::Vector3d marker(2.0, 0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    servoing.UpdateMarker(
        0.033 * i, ShelfMarker(marker + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))));
  }
  EXPECT_EQ(servoing.replan_count(), 1);
  EXPECT_LT((servoing.filtered_marker().position - marker).norm(), 0.015);
}

TEST(VisualServoing, MarkerMovingBeyondTheThresholdReplansSmoothly) {
  VisualServoing servoing(ShelfConfig());
  servoing.Start(ReferencePoint{});
  servoing.UpdateMarker(0.0, ShelfMarker({2.0, 0.0, 1.0}));
  const ReferencePoint before = servoing.Evaluate(1.0);
  // The object was pushed 0.2 m sideways; feed it until the filter follows.
  int replans = 0;
  for (int i = 0; i < 30; ++i) replans += servoing.UpdateMarker(1.0, ShelfMarker({2.0, 0.2, 1.0}));
  EXPECT_GE(replans, 1);
  const ReferencePoint after = servoing.Evaluate(1.0);
  // Re-planning starts from the current reference point: no jump in position..acceleration.
  EXPECT_TRUE(MatricesNear(after.position, before.position, 1e-9));
  EXPECT_TRUE(MatricesNear(after.velocity, before.velocity, 1e-9));
  EXPECT_TRUE(MatricesNear(after.acceleration, before.acceleration, 1e-9));
  EXPECT_NEAR(servoing.Evaluate(servoing.Duration()).position.y(), 0.2, 0.03);
}

TEST(VisualServoing, NonFiniteMarkerSamplesAreRejected) {
  VisualServoing servoing(ShelfConfig());
  servoing.Start(ReferencePoint{});
  Pose bad = ShelfMarker({1.0, 0.0, 1.0});
  bad.position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(servoing.UpdateMarker(0.0, bad));
  Pose zero = ShelfMarker({1.0, 0.0, 1.0});
  zero.orientation.coeffs().setZero();
  EXPECT_FALSE(servoing.UpdateMarker(0.0, zero));
  EXPECT_EQ(servoing.rejected_samples(), 2);
  EXPECT_FALSE(servoing.has_goal());
  EXPECT_TRUE(AllFinite(servoing.Evaluate(1.0)));
}

}  // namespace
}  // namespace sortie::controllers
