#include "controllers/closed_loop_quadrotor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;

RpytCommand Hover(double thrust_gain) {
  RpytCommand command;
  command.thrust = kGravity / thrust_gain;
  return command;
}

TEST(ClosedLoopQuadrotorModel, HoverThrustHoldsPositionExactly) {
  ClosedLoopQuadrotorModel model;
  QuadrotorState start;
  start.position = {1.0, 2.0, 3.0};
  model.Reset(start);
  for (int i = 0; i < 100; ++i) model.Step(Hover(model.config().thrust_gain), 0.01);
  EXPECT_TRUE(MatricesNear(model.state().position, start.position, 1e-12));
  EXPECT_TRUE(MatricesNear(model.acceleration(), Eigen::Vector3d::Zero(), 1e-12));
  EXPECT_NEAR(model.time(), 1.0, 1e-12);
}

TEST(ClosedLoopQuadrotorModel, AttitudeSettlesAtTheCommandAsASecondOrderSystem) {
  ClosedLoopQuadrotorModelConfig config;
  config.attitude_stiffness = {100.0, 100.0, 4.0};
  config.attitude_damping = {14.0, 14.0, 8.0};
  ClosedLoopQuadrotorModel model(config);
  model.Reset(QuadrotorState{});
  RpytCommand command = Hover(config.thrust_gain);
  command.roll = 0.1;
  command.pitch = -0.05;
  // ω_n = 10 rad/s, ζ = 0.7: the overshoot is exp(-ζπ/√(1-ζ²)) = 4.6 %.
  double peak_roll = 0.0;
  for (int i = 0; i < 400; ++i) {
    model.Step(command, 0.005);
    peak_roll = std::max(peak_roll, model.state().roll());
  }
  EXPECT_NEAR(model.state().roll(), 0.1, 1e-6);
  EXPECT_NEAR(model.state().pitch(), -0.05, 1e-6);
  EXPECT_NEAR(peak_roll, 0.1 * (1.0 + std::exp(-0.7 * std::numbers::pi / std::sqrt(1.0 - 0.49))),
              2e-4);
}

TEST(ClosedLoopQuadrotorModel, YawFollowsTheYawRateCommand) {
  ClosedLoopQuadrotorModel model;
  model.Reset(QuadrotorState{});
  RpytCommand command = Hover(model.config().thrust_gain);
  command.yaw_rate = 0.5;
  for (int i = 0; i < 400; ++i) model.Step(command, 0.01);
  // ψ_c = 0.5 t; with ξ̇_c feed-through the lag settles to zero.
  EXPECT_NEAR(model.state().yaw(), 2.0, 1e-3);
  EXPECT_NEAR(model.state().angular_velocity.z(), 0.5, 1e-3);
}

TEST(ClosedLoopQuadrotorModel, ThrustGainAndExternalAccelerationEnterTheTranslation41) {
  ClosedLoopQuadrotorModel model;
  model.Reset(QuadrotorState{});
  model.set_thrust_gain(0.18);
  model.set_external_acceleration({0.2, 0.0, 0.0});
  model.Step(Hover(0.2), 0.01);
  EXPECT_TRUE(MatricesNear(model.acceleration(),
                           Eigen::Vector3d(0.2, 0.0, 0.18 * kGravity / 0.2 - kGravity), 1e-9));
}

TEST(ClosedLoopQuadrotorModel, SensorBiasMakesTheVehicleHoldCommandMinusBias) {
  ClosedLoopQuadrotorModelConfig config;
  config.attitude_sensor_bias = {0.01, -0.008};
  ClosedLoopQuadrotorModel model(config);
  model.Reset(QuadrotorState{});
  for (int i = 0; i < 200; ++i) model.Step(Hover(config.thrust_gain), 0.01);
  EXPECT_NEAR(model.true_euler_angles().x(), -0.01, 1e-6);
  EXPECT_NEAR(model.true_euler_angles().y(), 0.008, 1e-6);
  EXPECT_NEAR(model.state().roll(), 0.0, 1e-6);  // what the autopilot believes
}

TEST(ClosedLoopQuadrotorModel, NonFiniteCommandLevelsTheVehicleWithTheLastThrust) {
  ClosedLoopQuadrotorModel model;
  model.Reset(QuadrotorState{});
  model.Step(Hover(model.config().thrust_gain), 0.01);
  RpytCommand bad;
  bad.roll = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 100; ++i) model.Step(bad, 0.01);
  EXPECT_TRUE(AllFinite(model.state()));
  EXPECT_NEAR(model.state().position.z(), 0.0, 1e-9);
}

}  // namespace
}  // namespace sortie::controllers
