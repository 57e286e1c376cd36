#include "controllers/mpc_tracking_cost.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <numbers>

#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;
using testing::NumericalGradient;
using testing::NumericalJacobian;

MpcTrackingWeights Weights() {
  MpcTrackingWeights weights;
  weights.state = Eigen::Vector3d(1.0, 2.0, 3.0);
  weights.control = Eigen::Vector2d(0.5, 0.25);
  weights.terminal = Eigen::Vector3d(10.0, 0.0, 5.0);
  return weights;
}

TEST(MpcTrackingCostTest, GradientsAndHessiansMatchFiniteDifferences) {
  MpcTrackingCost cost(3, 2, 4, Weights(), {2});
  cost.SetStageReference(1, Eigen::Vector3d(0.5, -1.0, 3.0), Eigen::Vector2d(1.0, 2.0));
  cost.SetTerminalReference(Eigen::Vector3d(1.0, 1.0, -3.0));
  const Eigen::Vector3d x(0.2, 0.4, -2.9);
  const Eigen::Vector2d u(0.3, -0.1);
  Eigen::VectorXd lx(3), lu(2);
  Eigen::MatrixXd lxx(3, 3), luu(2, 2), lux(2, 3);
  cost.StageDerivatives(1, x, u, &lx, &lu, &lxx, &luu, &lux);
  const auto stage_x = [&](const Eigen::VectorXd& v) { return cost.StageCost(1, v, u); };
  const auto stage_u = [&](const Eigen::VectorXd& v) { return cost.StageCost(1, x, v); };
  EXPECT_TRUE(MatricesNear(lx, NumericalGradient(stage_x, x), 1e-6));
  EXPECT_TRUE(MatricesNear(lu, NumericalGradient(stage_u, u), 1e-6));
  const auto gradient_x = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    Eigen::VectorXd gx(3), gu(2);
    Eigen::MatrixXd hxx(3, 3), huu(2, 2), hux(2, 3);
    cost.StageDerivatives(1, v, u, &gx, &gu, &hxx, &huu, &hux);
    Eigen::VectorXd g(5);
    g << gx, gu;
    return g;
  };
  const Eigen::MatrixXd second = NumericalJacobian(gradient_x, x);
  EXPECT_TRUE(MatricesNear(lxx, second.topRows(3), 1e-6));
  EXPECT_TRUE(MatricesNear(lux, second.bottomRows(2), 1e-6));
  EXPECT_TRUE(MatricesNear(luu, Eigen::Matrix2d(Eigen::Vector2d(0.5, 0.25).asDiagonal()), 0.0));

  Eigen::VectorXd tx(3);
  Eigen::MatrixXd txx(3, 3);
  cost.TerminalDerivatives(x, &tx, &txx);
  const auto terminal = [&](const Eigen::VectorXd& v) { return cost.TerminalCost(v); };
  EXPECT_TRUE(MatricesNear(tx, NumericalGradient(terminal, x), 1e-6));
}

TEST(MpcTrackingCostTest, AngleErrorsAreWrappedTheShortWayRound) {
  MpcTrackingCost cost(3, 2, 1, Weights(), {2});
  cost.SetStageReference(0, Eigen::Vector3d(0.0, 0.0, std::numbers::pi - 0.1),
                         Eigen::Vector2d::Zero());
  const Eigen::Vector3d x(0.0, 0.0, -std::numbers::pi + 0.1);  // 0.2 rad away, not 2π - 0.2
  EXPECT_NEAR(cost.StageCost(0, x, Eigen::Vector2d::Zero()), 0.5 * 3.0 * 0.04, 1e-12);
}

TEST(MpcTrackingCostTest, SampleReferenceEvaluatesTheFunctionAtEachStageTime) {
  MpcTrackingCost cost(3, 2, 5, Weights());
  const bool finite = cost.SampleReference(
      [](double t, Eigen::VectorXd* x, Eigen::VectorXd* u) {
        *x = Eigen::Vector3d(t, 2.0 * t, 0.0);
        *u = Eigen::Vector2d(t, 0.0);
      },
      1.0, 0.1);
  EXPECT_TRUE(finite);
  EXPECT_NEAR(cost.desired_states()[5](0), 1.5, 1e-12);
  EXPECT_NEAR(cost.desired_controls()[2](0), 1.2, 1e-12);
  EXPECT_FALSE(cost.SampleReference(
      [](double, Eigen::VectorXd* x, Eigen::VectorXd* u) {
        x->setConstant(std::numeric_limits<double>::quiet_NaN());
        u->setZero();
      },
      0.0, 0.1));
}

}  // namespace
}  // namespace sortie::controllers
