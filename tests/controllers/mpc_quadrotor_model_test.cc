#include "controllers/mpc_quadrotor_model.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "controllers/mpc_aerial_manipulator_model.h"
#include "controllers/types.h"
#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;
using testing::NumericalJacobian;

// next = f(x, u) as a function of the stacked [x; u].
Eigen::VectorXd StepStacked(const DdpDynamics& model, const Eigen::VectorXd& xu) {
  const int n = model.StateDim(), m = model.ControlDim();
  Eigen::VectorXd next(n);
  model.Step(xu.head(n), xu.tail(m), &next);
  return next;
}

// Checks A, B and the Stagewise-Newton terms Σ λ_i ∇²f_i against central differences of f and of
// ∇(λ'f) = [A'λ; B'λ].
void ExpectDerivativesMatchFiniteDifferences(const DdpDynamics& model, const Eigen::VectorXd& x,
                                             const Eigen::VectorXd& u,
                                             const Eigen::VectorXd& lambda) {
  const int n = model.StateDim(), m = model.ControlDim();
  Eigen::VectorXd xu(n + m);
  xu << x, u;
  Eigen::MatrixXd a(n, n), b(n, m);
  model.Linearize(x, u, &a, &b);
  const Eigen::MatrixXd numerical =
      NumericalJacobian([&](const Eigen::VectorXd& v) { return StepStacked(model, v); }, xu);
  EXPECT_TRUE(MatricesNear(a, numerical.leftCols(n), 1e-6));
  EXPECT_TRUE(MatricesNear(b, numerical.rightCols(m), 1e-6));

  Eigen::MatrixXd fxx(n, n), fux(m, n), fuu(m, m);
  ASSERT_TRUE(model.SecondOrderTerms(x, u, lambda, &fxx, &fux, &fuu));
  const Eigen::MatrixXd hessian = NumericalJacobian(
      [&](const Eigen::VectorXd& v) {
        Eigen::MatrixXd av(n, n), bv(n, m);
        model.Linearize(v.head(n), v.tail(m), &av, &bv);
        Eigen::VectorXd gradient(n + m);
        gradient << av.transpose() * lambda, bv.transpose() * lambda;
        return gradient;
      },
      xu);
  EXPECT_TRUE(MatricesNear(fxx, hessian.topLeftCorner(n, n), 1e-6));
  EXPECT_TRUE(MatricesNear(fux, hessian.bottomLeftCorner(m, n), 1e-6));
  EXPECT_TRUE(MatricesNear(fuu, hessian.bottomRightCorner(m, m), 1e-6));
}

Eigen::VectorXd Ramp(int size, double start, double step) {
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v(i) = start + step * i * ((i % 2 == 0) ? 1.0 : -1.0);
  return v;
}

TEST(MpcQuadrotorModelTest, ThrustDirectionDerivativesMatchFiniteDifferences) {
  const Eigen::Vector3d euler(0.3, -0.4, 2.1);
  const ThrustDirection z = EvaluateThrustDirection(euler);
  EXPECT_TRUE(MatricesNear(z.value, RotationFromEuler(euler) * Eigen::Vector3d::UnitZ(), 1e-12));
  const auto value = [](const Eigen::VectorXd& e) -> Eigen::VectorXd {
    return EvaluateThrustDirection(e).value;
  };
  EXPECT_TRUE(MatricesNear(z.jacobian, NumericalJacobian(value, euler), 1e-8));
  for (int i = 0; i < 3; ++i) {
    const auto row = [i](const Eigen::VectorXd& e) -> Eigen::VectorXd {
      return EvaluateThrustDirection(e).jacobian.row(i).transpose();
    };
    EXPECT_TRUE(MatricesNear(z.hessian[i], NumericalJacobian(row, euler), 1e-8)) << "axis " << i;
  }
}

TEST(MpcQuadrotorModelTest, JacobiansAndSecondOrderTermsMatchFiniteDifferences) {
  MpcQuadrotorParameters parameters;
  parameters.external_acceleration = Eigen::Vector3d(0.1, -0.2, 0.05);
  parameters.command_rate_feedforward = Eigen::Vector3d(0.0, 0.5, 1.0);
  const MpcQuadrotorModel model(parameters, 0.02);
  Eigen::VectorXd x = Ramp(15, 0.1, 0.07);
  x.segment<3>(MpcQuadrotorModel::kEuler) = Eigen::Vector3d(0.2, -0.3, 1.2);
  const Eigen::Vector4d u(52.0, 0.4, -0.3, 0.2);
  ExpectDerivativesMatchFiniteDifferences(model, x, u, Ramp(15, 1.0, 0.3));
}

TEST(MpcQuadrotorModelTest, DesiredHoverStateIsAFixedPoint) {
  const MpcQuadrotorModel model(MpcQuadrotorParameters{}, 0.02);
  ReferencePoint hover;
  hover.position = Eigen::Vector3d(1.0, 2.0, 3.0);
  hover.yaw = 0.7;
  Eigen::VectorXd x(15), u(4), next(15);
  model.DesiredState(hover, &x, &u);
  EXPECT_NEAR(u(MpcQuadrotorModel::kThrust), kGravity / 0.2, 1e-12);
  model.Step(x, u, &next);
  EXPECT_TRUE(MatricesNear(next, x, 1e-12));
}

TEST(MpcQuadrotorModelTest, FreeFallMatchesTheExactParabola) {
  const double h = 0.02;
  const MpcQuadrotorModel model(MpcQuadrotorParameters{}, h);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(15), next(15);
  x(MpcQuadrotorModel::kVelocity) = 1.0;
  const Eigen::Vector4d u = Eigen::Vector4d::Zero();
  for (int i = 0; i < 50; ++i) {
    model.Step(x, u, &next);
    x = next;
  }
  const double t = 50 * h;
  EXPECT_NEAR(x(MpcQuadrotorModel::kPosition + 2), -0.5 * kGravity * t * t, 1e-12);
  EXPECT_NEAR(x(MpcQuadrotorModel::kPosition), t, 1e-12);
}

TEST(MpcQuadrotorModelTest, DesiredAttitudeProducesTheReferenceAcceleration) {
  const MpcQuadrotorModel model(MpcQuadrotorParameters{}, 0.02);
  ReferencePoint reference;
  reference.acceleration = Eigen::Vector3d(1.5, -0.8, 0.4);
  reference.yaw = -2.0;
  Eigen::VectorXd x(15), u(4);
  model.DesiredState(reference, &x, &u);
  const Eigen::Vector3d acceleration =
      kGravityVector + 0.2 * u(0) * EvaluateThrustDirection(x.segment<3>(3)).value;
  EXPECT_TRUE(MatricesNear(acceleration, reference.acceleration, 1e-12));
}

TEST(MpcAerialManipulatorModelTest, JacobiansAndSecondOrderTermsMatchFiniteDifferences) {
  MpcAerialManipulatorParameters parameters;
  parameters.quadrotor.external_acceleration = Eigen::Vector3d(0.1, 0.0, -0.1);
  const MpcAerialManipulatorModel model(parameters, 0.02);
  Eigen::VectorXd x = Ramp(22, 0.05, 0.04);
  x.segment<3>(MpcAerialManipulatorModel::kEuler) = Eigen::Vector3d(-0.2, 0.25, 0.8);
  x(MpcAerialManipulatorModel::kThrustGain) = 0.21;
  Eigen::VectorXd u(6);
  u << 48.0, 0.3, -0.2, 0.1, 0.2, -0.3;
  ExpectDerivativesMatchFiniteDifferences(model, x, u, Ramp(22, -0.5, 0.2));
}

TEST(MpcAerialManipulatorModelTest, ClampedJointRateHasZeroSlope) {
  const MpcAerialManipulatorModel model(MpcAerialManipulatorParameters{}, 0.02);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(22), u = Eigen::VectorXd::Zero(6), next(22);
  x(MpcAerialManipulatorModel::kThrustGain) = 0.2;
  x(MpcAerialManipulatorModel::kJointRate) = 0.69;
  x(MpcAerialManipulatorModel::kJointCommand) = 2.0;  // far ahead: the servo saturates
  model.Step(x, u, &next);
  EXPECT_DOUBLE_EQ(next(MpcAerialManipulatorModel::kJointRate), 0.7);  // (5.7)
  ExpectDerivativesMatchFiniteDifferences(model, x, u, Ramp(22, 0.3, 0.1));
}

TEST(MpcAerialManipulatorModelTest, JointRatesNeverExceedTheServoLimit) {
  const MpcAerialManipulatorModel model(MpcAerialManipulatorParameters{}, 0.02);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(22), next(22);
  x(MpcAerialManipulatorModel::kThrustGain) = 0.2;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(6);
  u(MpcAerialManipulatorModel::kThrust) = kGravity / 0.2;
  u.tail<2>() = Eigen::Vector2d(3.0, -3.0);
  for (int i = 0; i < 200; ++i) {
    model.Step(x, u, &next);
    x = next;
    ASSERT_LE(x.segment<2>(MpcAerialManipulatorModel::kJointRate).cwiseAbs().maxCoeff(),
              0.7 + 1e-12);
  }
  // Hover thrust with k_t as a state keeps the platform still.
  EXPECT_NEAR(x.segment<3>(MpcAerialManipulatorModel::kPosition).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace sortie::controllers
