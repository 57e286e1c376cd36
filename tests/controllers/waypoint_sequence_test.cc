#include "controllers/waypoint_sequence.h"

#include <gtest/gtest.h>

#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;

TEST(WaypointSequence, VisitsEachWaypointAtRestAndHolds) {
  const std::vector<Waypoint> waypoints = {
      {Eigen::Vector3d(1.0, 0.0, 1.0), 0.0, 1.0},
      {Eigen::Vector3d(1.0, 1.0, 1.5), 1.0, 0.5},
      {Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, 0.0},
  };
  const WaypointSequence sequence(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, waypoints);
  ASSERT_EQ(sequence.size(), 3u);
  const double first = PolynomialReference::RestToRestDuration(1.0, 0.0);
  EXPECT_EQ(sequence.WaypointIndex(0.0), 0);
  EXPECT_EQ(sequence.WaypointIndex(first + 0.5), 0);  // holding at waypoint 0
  EXPECT_TRUE(MatricesNear(sequence.Evaluate(first + 0.5).position, waypoints[0].position, 1e-12));
  EXPECT_TRUE(
      MatricesNear(sequence.Evaluate(first + 0.5).velocity, Eigen::Vector3d::Zero(), 1e-12));
  EXPECT_EQ(sequence.WaypointIndex(first + 1.0 + 1e-6), 1);
  EXPECT_TRUE(
      MatricesNear(sequence.Evaluate(sequence.Duration()).position, waypoints[2].position, 1e-12));
  EXPECT_TRUE(sequence.Finished(sequence.Duration()));
  EXPECT_EQ(sequence.WaypointIndex(1e3), 2);
}

TEST(WaypointSequence, ReferenceIsContinuousAcrossSegmentBoundaries) {
  const WaypointSequence sequence(
      Eigen::Vector3d::Zero(), 3.0,
      {{Eigen::Vector3d(0.5, 0.0, 0.0), -3.0, 0.0}, {Eigen::Vector3d(0.5, 0.5, 0.0), -2.5, 0.0}});
  double previous_yaw = sequence.Evaluate(0.0).yaw;
  Eigen::Vector3d previous = sequence.Evaluate(0.0).position;
  for (double t = 0.0; t <= sequence.Duration(); t += 1e-3) {
    const ReferencePoint p = sequence.Evaluate(t);
    EXPECT_LT((p.position - previous).norm(), 2e-3) << t;
    EXPECT_LT(std::abs(p.yaw - previous_yaw), 2e-3) << t;  // unwrapped through ±π
    previous = p.position;
    previous_yaw = p.yaw;
  }
}

TEST(WaypointSequence, EmptySequenceHoldsTheStart) {
  const WaypointSequence sequence(Eigen::Vector3d(1, 2, 3), 0.5, {});
  EXPECT_EQ(sequence.WaypointIndex(0.0), -1);
  EXPECT_DOUBLE_EQ(sequence.Duration(), 0.0);
  EXPECT_TRUE(MatricesNear(sequence.Evaluate(1.0).position, Eigen::Vector3d(1, 2, 3), 0.0));
}

}  // namespace
}  // namespace sortie::controllers
