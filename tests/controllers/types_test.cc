#include "controllers/types.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;

TEST(Types, RotationFromEulerIsZyxAndRoundTrips) {
  const Eigen::Vector3d euler(0.1, -0.2, 2.5);
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(MatricesNear(RotationFromEuler(euler), expected, 1e-12));
  EXPECT_TRUE(MatricesNear(EulerFromRotation(expected), euler, 1e-12));
}

TEST(Types, BodyRatesMatchTheDerivativeOfTheRotation) {
  // Ṙ = R ω̂ with ω = W(ξ) ξ̇: compare against a finite difference of R(ξ + t ξ̇).
  const Eigen::Vector3d euler(0.3, -0.4, 1.0), euler_rates(0.5, -0.7, 0.9);
  const Eigen::Vector3d omega = BodyRatesFromEulerRates(euler, euler_rates);
  const Eigen::VectorXd r_dot = testing::NumericalDerivative(
      [&](double t) -> Eigen::VectorXd {
        const Eigen::Matrix3d r = RotationFromEuler(euler + t * euler_rates);
        return Eigen::Map<const Eigen::VectorXd>(r.data(), 9);
      },
      0.0);
  Eigen::Matrix3d omega_hat;
  omega_hat << 0, -omega.z(), omega.y(), omega.z(), 0, -omega.x(), -omega.y(), omega.x(), 0;
  const Eigen::Matrix3d expected = RotationFromEuler(euler) * omega_hat;
  EXPECT_TRUE(MatricesNear(Eigen::Map<const Eigen::Matrix3d>(r_dot.data()), expected, 1e-8));
  EXPECT_TRUE(MatricesNear(EulerRatesFromBodyRates(euler, omega), euler_rates, 1e-12));
}

TEST(Types, WrapAngleMapsIntoMinusPiToPi) {
  EXPECT_NEAR(WrapAngle(3.0 * std::numbers::pi / 2.0), -std::numbers::pi / 2.0, 1e-12);
  EXPECT_NEAR(WrapAngle(-3.0 * std::numbers::pi / 2.0), std::numbers::pi / 2.0, 1e-12);
  EXPECT_NEAR(WrapAngle(std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(WrapAngle(0.25), 0.25, 1e-15);
}

TEST(Types, AllFiniteDetectsNanAndInfInAnyField) {
  QuadrotorState state;
  EXPECT_TRUE(AllFinite(state));
  state.angular_velocity.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(AllFinite(state));
  ReferencePoint reference;
  EXPECT_TRUE(AllFinite(reference));
  reference.snap.z() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(AllFinite(reference));
  RpytCommand command;
  command.yaw_rate = -std::numeric_limits<double>::infinity();
  EXPECT_FALSE(AllFinite(command));
  EXPECT_EQ(ToString(ControllerStatus::kConverged), "converged");
  EXPECT_EQ(ToString(CriticalReason::kNonFiniteInput), "non-finite input");
  EXPECT_EQ(ToString(CriticalReason::kNoStateEstimate), "no state estimate");
}

}  // namespace
}  // namespace sortie::controllers
