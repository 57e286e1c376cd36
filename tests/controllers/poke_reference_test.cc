#include "controllers/poke_reference.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;
using testing::NumericalDerivative;

TEST(PokeReference, StartsAtRestAtTheStandoffAndReachesTwiceTheAmplitudeAtHalfPeriod) {
  PokeReferenceConfig config;
  config.amplitude = 0.05;
  config.period = 2.0;
  const Eigen::Vector3d standoff(1.0, 2.0, 0.8);
  const PokeReference poke(standoff, Eigen::Vector3d(0.0, 3.0, 0.0), 0.4, config);
  ASSERT_TRUE(poke.valid());
  const ReferencePoint start = poke.Evaluate(0.0);
  EXPECT_TRUE(MatricesNear(start.position, standoff, 1e-15));
  EXPECT_TRUE(MatricesNear(start.velocity, Eigen::Vector3d::Zero(), 1e-15));
  EXPECT_TRUE(
      MatricesNear(poke.Evaluate(1.0).position, standoff + Eigen::Vector3d(0, 0.1, 0), 1e-12));
  EXPECT_TRUE(MatricesNear(poke.Evaluate(2.0).position, standoff, 1e-12));
  EXPECT_DOUBLE_EQ(poke.Evaluate(0.7).yaw, 0.4);
  EXPECT_TRUE(std::isinf(poke.Duration()));
}

TEST(PokeReference, MotionStaysOnTheNormalLineConstantInTheTargetPlane) {
  const Eigen::Vector3d normal = Eigen::Vector3d(1.0, -1.0, 0.5).normalized();
  const PokeReference poke(Eigen::Vector3d::Zero(), normal, 0.0);
  for (double t = 0.0; t < 5.0; t += 0.13) {
    const Eigen::Vector3d p = poke.Evaluate(t).position;
    EXPECT_NEAR((p - p.dot(normal) * normal).norm(), 0.0, 1e-15) << t;
    EXPECT_GE(p.dot(normal), -1e-15);
  }
}

TEST(PokeReference, DerivativesThroughSnapMatchFiniteDifferences) {
  const PokeReference poke(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d::UnitX(), 0.0,
                           PokeReferenceConfig{0.04, 1.5, 0});
  const auto field = [&](auto member) {
    return [&, member](double s) -> Eigen::VectorXd { return poke.Evaluate(s).*member; };
  };
  for (double t : {0.2, 0.9, 2.3}) {
    const ReferencePoint p = poke.Evaluate(t);
    EXPECT_TRUE(
        MatricesNear(NumericalDerivative(field(&ReferencePoint::position), t), p.velocity, 1e-8));
    EXPECT_TRUE(MatricesNear(NumericalDerivative(field(&ReferencePoint::velocity), t),
                             p.acceleration, 1e-8));
    EXPECT_TRUE(
        MatricesNear(NumericalDerivative(field(&ReferencePoint::acceleration), t), p.jerk, 1e-7));
    EXPECT_TRUE(MatricesNear(NumericalDerivative(field(&ReferencePoint::jerk), t), p.snap, 1e-7));
  }
}

TEST(PokeReference, FiniteCyclesEndAtRestAndAZeroNormalHoldsTheStandoff) {
  const PokeReference poke(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.0,
                           PokeReferenceConfig{0.05, 2.0, 3});
  EXPECT_DOUBLE_EQ(poke.Duration(), 6.0);
  EXPECT_TRUE(poke.Finished(6.0));
  EXPECT_TRUE(MatricesNear(poke.Evaluate(7.0).position, Eigen::Vector3d::Zero(), 1e-12));
  EXPECT_TRUE(MatricesNear(poke.Evaluate(7.0).acceleration, Eigen::Vector3d::Zero(), 0.0));
  const PokeReference degenerate(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d::Zero(), 0.0);
  EXPECT_FALSE(degenerate.valid());
  EXPECT_TRUE(MatricesNear(degenerate.Evaluate(0.5).position, Eigen::Vector3d(1, 1, 1), 0.0));
}

}  // namespace
}  // namespace sortie::controllers
