#include "controllers/polynomial_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;
using testing::NumericalDerivative;

Eigen::Vector4d Stack(const Eigen::Vector3d& v, double yaw) { return {v.x(), v.y(), v.z(), yaw}; }

TEST(PolynomialReference, RestToRestMatchesTheEndsAndHasZeroDerivativesUpToSnap) {
  const PolynomialReference reference = PolynomialReference::RestToRest(
      {0.5, -1.0, 1.2}, 0.3, {2.5, 0.0, 1.0}, -0.4, PolynomialReferenceConfig{});
  const double t_end = reference.Duration();
  EXPECT_TRUE(
      MatricesNear(reference.Derivative(0.0, 0), Eigen::Vector4d(0.5, -1.0, 1.2, 0.3), 1e-12));
  EXPECT_TRUE(
      MatricesNear(reference.Derivative(t_end, 0), Eigen::Vector4d(2.5, 0.0, 1.0, -0.4), 1e-12));
  for (int order = 1; order <= 4; ++order) {
    EXPECT_TRUE(MatricesNear(reference.Derivative(0.0, order), Eigen::Vector4d::Zero(), 1e-12))
        << order;
    EXPECT_TRUE(MatricesNear(reference.Derivative(t_end, order), Eigen::Vector4d::Zero(), 1e-11))
        << order;
  }
}

TEST(PolynomialReference, MovingBoundaryConditionsHoldUpToTheFourthDerivative) {
  ReferencePoint start, end;
  start.position = {0.0, 1.0, 2.0};
  start.velocity = {0.3, -0.2, 0.1};
  start.acceleration = {0.5, 0.0, -0.4};
  start.jerk = {-1.0, 2.0, 0.5};
  start.snap = {3.0, -1.0, 0.0};
  start.yaw = 3.0;
  start.yaw_rate = 0.2;
  end.position = {1.0, 0.0, 1.5};
  end.velocity = {0.0, 0.1, 0.0};
  end.acceleration = {0.2, 0.0, 0.0};
  end.jerk = {0.0, 0.0, 0.3};
  end.snap = {0.0, 0.4, 0.0};
  end.yaw = -3.0;  // the short way round: 3.0 + 0.283
  const PolynomialReference reference(start, end, 2.5);
  const double end_yaw = 3.0 + (2.0 * std::numbers::pi - 6.0);
  const auto check = [&](double t, const ReferencePoint& p, double yaw) {
    EXPECT_TRUE(MatricesNear(reference.Derivative(t, 0), Stack(p.position, yaw), 1e-10));
    EXPECT_TRUE(MatricesNear(reference.Derivative(t, 1), Stack(p.velocity, p.yaw_rate), 1e-10));
    EXPECT_TRUE(MatricesNear(reference.Derivative(t, 2), Stack(p.acceleration, 0.0), 1e-10));
    EXPECT_TRUE(MatricesNear(reference.Derivative(t, 3), Stack(p.jerk, 0.0), 1e-9));
    EXPECT_TRUE(MatricesNear(reference.Derivative(t, 4), Stack(p.snap, 0.0), 1e-9));
  };
  check(0.0, start, 3.0);
  check(2.5, end, end_yaw);
}

TEST(PolynomialReference, EvaluatedDerivativesMatchFiniteDifferences) {
  const PolynomialReference reference =
      PolynomialReference::RestToRest({0.0, 0.0, 1.0}, 0.0, {2.0, 1.0, 1.5}, 1.0);
  for (double t : {0.3, 1.1, 2.0, reference.Duration() - 0.4}) {
    const auto field = [&](auto member) {
      return [&, member](double s) -> Eigen::VectorXd { return reference.Evaluate(s).*member; };
    };
    const ReferencePoint p = reference.Evaluate(t);
    EXPECT_TRUE(
        MatricesNear(NumericalDerivative(field(&ReferencePoint::position), t), p.velocity, 1e-7));
    EXPECT_TRUE(MatricesNear(NumericalDerivative(field(&ReferencePoint::velocity), t),
                             p.acceleration, 1e-7));
    EXPECT_TRUE(
        MatricesNear(NumericalDerivative(field(&ReferencePoint::acceleration), t), p.jerk, 1e-6));
    EXPECT_TRUE(MatricesNear(NumericalDerivative(field(&ReferencePoint::jerk), t), p.snap, 1e-6));
    EXPECT_NEAR(NumericalDerivative([&](double s) { return reference.Evaluate(s).yaw; }, t),
                p.yaw_rate, 1e-7);
    // Evaluate and Derivative agree.
    EXPECT_TRUE(MatricesNear(reference.Derivative(t, 3).head<3>(), p.jerk, 1e-12));
  }
}

TEST(PolynomialReference, DurationKeepsThePeakSpeedAtTheLimitWithAMinimum) {
  PolynomialReferenceConfig config;
  config.max_speed = 0.8;
  config.max_yaw_rate = 0.5;
  config.min_duration = 2.0;
  const PolynomialReference reference =
      PolynomialReference::RestToRest({0.0, 0.0, 1.0}, 0.0, {2.0, 0.0, 1.0}, 0.0, config);
  EXPECT_NEAR(reference.Duration(), PolynomialReference::kRestToRestPeakSpeedFactor * 2.0 / 0.8,
              1e-12);
  double peak = 0.0;
  for (double t = 0.0; t <= reference.Duration(); t += 1e-3) {
    peak = std::max(peak, reference.Evaluate(t).velocity.norm());
  }
  EXPECT_NEAR(peak, 0.8, 1e-6);
  EXPECT_DOUBLE_EQ(PolynomialReference::RestToRestDuration(0.05, 0.0, config), 2.0);
  config.min_duration = 0.1;
  config.max_acceleration = 0.5;
  EXPECT_NEAR(PolynomialReference::RestToRestDuration(0.3, 0.0, config),
              std::sqrt(PolynomialReference::kRestToRestPeakAccelerationFactor * 0.3 / 0.5), 1e-12);
  EXPECT_NEAR(PolynomialReference::RestToRestDuration(0.0, 1.5, config),
              PolynomialReference::kRestToRestPeakSpeedFactor * 1.5 / 0.5, 1e-12);
}

TEST(PolynomialReference, ShortMovesAreSlowedToThePeakAcceleration) {
  PolynomialReferenceConfig config;
  config.max_speed = 1.0;
  config.max_acceleration = 0.6;
  const PolynomialReference reference =
      PolynomialReference::RestToRest({0.0, 0.0, 1.0}, 0.0, {0.0, 0.5, 1.0}, 0.0, config);
  double peak = 0.0;
  for (double t = 0.0; t <= reference.Duration(); t += 1e-4) {
    peak = std::max(peak, reference.Evaluate(t).acceleration.norm());
  }
  EXPECT_NEAR(peak, 0.6, 1e-6);
}

TEST(PolynomialReference, EvaluationOutsideTheDurationHoldsTheEnds) {
  const PolynomialReference reference =
      PolynomialReference::RestToRest({0.0, 0.0, 1.0}, 0.0, {1.0, 0.0, 1.0}, 0.0);
  EXPECT_TRUE(MatricesNear(reference.Evaluate(-1.0).position, Eigen::Vector3d(0, 0, 1), 1e-12));
  EXPECT_TRUE(MatricesNear(reference.Evaluate(100.0).position, Eigen::Vector3d(1, 0, 1), 1e-12));
  EXPECT_TRUE(MatricesNear(reference.Evaluate(100.0).velocity, Eigen::Vector3d::Zero(), 1e-12));
  EXPECT_TRUE(reference.Finished(100.0));
  EXPECT_FALSE(reference.Finished(0.5));
}

}  // namespace
}  // namespace sortie::controllers
