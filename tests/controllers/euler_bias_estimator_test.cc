#include "controllers/euler_bias_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "controllers/acceleration_controller.h"
#include "controllers/closed_loop_quadrotor_model.h"
#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;

TEST(EulerBiasEstimator, RecoversTheBiasOfATiltedAcceleratingVehicle610) {
  // True attitude ξ, reported ξ + b; the vehicle accelerates along its true thrust axis.
  const Eigen::Vector3d true_euler(0.15, -0.1, 1.2);
  const Eigen::Vector2d bias(0.009, -0.006);
  Eigen::Vector3d reported = true_euler;
  reported.head<2>() += bias;
  const Eigen::Vector3d acceleration =
      RotationFromEuler(true_euler) * Eigen::Vector3d::UnitZ() * 10.5 + kGravityVector;
  const Eigen::Vector3d a_acc = RotationFromEuler(reported).transpose() * acceleration;
  EulerBiasEstimatorConfig config;
  config.mixing_gain = 1.0;
  EulerBiasEstimator estimator(config);
  Eigen::Vector2d angles;
  ASSERT_TRUE(estimator.AccelerationAngles(reported, a_acc, &angles));
  EXPECT_TRUE(MatricesNear(angles, true_euler.head<2>(), 1e-12));
  ASSERT_TRUE(estimator.Update(reported, a_acc));
  EXPECT_TRUE(MatricesNear(estimator.bias(), bias, 1e-12));  // (6.11)
}

TEST(EulerBiasEstimator, CompensatingTheBiasRemovesTheHoverDrift611) {
  // A 0.6° roll bias makes the PD loop hold a lateral offset of g·tan(b)/K_p; feeding the
  // estimated bias to the controller removes it.
  ClosedLoopQuadrotorModelConfig plant;
  plant.attitude_sensor_bias = {0.01, -0.008};
  const auto hover_offset = [&](bool compensate) {
    ClosedLoopQuadrotorModel model(plant);
    QuadrotorState start;
    start.position = {0.0, 0.0, 1.0};
    model.Reset(start);
    AccelerationController controller;
    EulerBiasEstimator estimator;
    ReferencePoint reference;
    reference.position = start.position;
    for (int i = 0; i < 2000; ++i) {
      if (compensate) controller.set_attitude_bias(estimator.bias());
      model.Step(controller.Compute(model.state(), reference).command, 0.01);
      estimator.Update(model.state().euler_angles, model.body_acceleration());
    }
    return Eigen::Vector2d((model.state().position - start.position).head<2>());
  };
  const Eigen::Vector2d uncompensated = hover_offset(false);
  const double k_p = AccelerationControllerConfig{}.position_gain_xy;
  EXPECT_NEAR(uncompensated.norm(),
              std::hypot(kGravity * std::tan(0.01), kGravity * std::tan(0.008)) / k_p, 2e-3);
  EXPECT_LT(hover_offset(true).norm(), 1e-3);
}

TEST(EulerBiasEstimator, RejectsNonFiniteAndFreeFallSamplesAndClamps) {
  EulerBiasEstimatorConfig config;
  config.mixing_gain = 1.0;
  config.max_bias = 0.02;
  EulerBiasEstimator estimator(config);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(estimator.Update(Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(estimator.Update(Eigen::Vector3d::Zero(), kGravityVector));  // free fall
  EXPECT_TRUE(MatricesNear(estimator.bias(), Eigen::Vector2d::Zero(), 0.0));
  ASSERT_TRUE(estimator.Update(Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Vector3d::Zero()));
  EXPECT_NEAR(estimator.bias().x(), 0.02, 1e-15);
}

}  // namespace
}  // namespace sortie::controllers
