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

// Seed 37 of the default campaign (thesis fault mix), in PrePick: the planar PnP of the 5 cm
// package marker flips between its two pose solutions every few frames (the goal, 0.6 m off the
// marker, jumps with it and the servo re-plans every sample), and then converges for three
// frames to a pose 1.8·10^9 m away. Accepted, that sample made a 7·10^8 s polynomial whose
// solve lost its start point, and each re-plan from its state compounded it to 10^222 m.
class FlippingMarker {
 public:
  Pose At(int sample) const {
    const Eigen::Quaterniond flipped =
        facing_ * Eigen::Quaterniond(Eigen::AngleAxisd(1.4, Eigen::Vector3d::UnitX()));
    Pose marker{{2.0, 0.0, 1.0}, sample % 3 == 0 ? flipped : facing_};
    if (sample >= 42 && sample < 45) marker.position = {1.46e9, -1.04e9, -1.67e8};
    return marker;
  }

 private:
  Eigen::Quaterniond facing_ = ShelfMarker({0.0, 0.0, 0.0}).orientation;
};

VisualServoingConfig SlowApproachConfig() {
  VisualServoingConfig config = ShelfConfig();
  config.marker_filter_gain = 0.1;                                // RobotSystemConfig's
  config.replan_distance = 0.04;                                  // m
  config.polynomial = PolynomialReferenceConfig{0.12, 0.3, 3.0};  // the approach polynomial
  return config;
}

TEST(VisualServoing, AMarkerPoseFartherThanTheCameraCanSeeIsRejectedAndTheReferenceStaysBounded) {
  VisualServoing servoing(SlowApproachConfig());
  ReferencePoint start;
  start.position = {0.0, 0.0, 1.0};
  servoing.Start(start);
  const FlippingMarker marker;
  double farthest = 0.0;
  for (int i = 0; i < 3000; ++i) {  // 30 s at the 100 Hz control rate
    const double t = 0.01 * i;
    servoing.UpdateMarker(t, marker.At(i));
    const ReferencePoint reference = servoing.Evaluate(t);
    ASSERT_TRUE(AllFinite(reference)) << "t = " << t;
    farthest = std::max(farthest, (reference.position - start.position).norm());
  }
  EXPECT_EQ(servoing.rejected_samples(), 3);
  EXPECT_EQ(servoing.refused_replans(), 0);
  // The goal is 0.6 m in front of a marker 2 m away: the reference never leaves that box.
  EXPECT_LT(farthest, 3.0);
  EXPECT_LT((servoing.filtered_marker().position - Eigen::Vector3d(2.0, 0.0, 1.0)).norm(), 1e-6);
}

TEST(VisualServoing, AReplanWhosePolynomialLosesItsStartIsRefusedAndTheReferenceDoesNotJump) {
  // With the range gate off the 10^9 m sample reaches the filter: the goal is 10^8 m away and
  // the polynomial to it cannot hold its start point in double precision.
  VisualServoingConfig config = SlowApproachConfig();
  config.max_marker_range = std::numeric_limits<double>::infinity();
  VisualServoing servoing(config);
  servoing.Start(ReferencePoint{});
  const FlippingMarker marker;
  ReferencePoint previous = servoing.Evaluate(0.0);
  for (int i = 0; i < 300; ++i) {
    const double t = 0.01 * i;
    servoing.UpdateMarker(t, marker.At(i));
    const ReferencePoint reference = servoing.Evaluate(t);
    ASSERT_TRUE(AllFinite(reference)) << "t = " << t;
    // 0.01 s at the approach's peak speed of 0.12 m/s: never a jump.
    ASSERT_LT((reference.position - previous.position).norm(), 0.01) << "t = " << t;
    previous = reference;
  }
  EXPECT_EQ(servoing.rejected_samples(), 0);
  EXPECT_GT(servoing.refused_replans(), 0);
}

}  // namespace
}  // namespace sortie::controllers
