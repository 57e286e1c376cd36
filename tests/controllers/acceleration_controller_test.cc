#include "controllers/acceleration_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;

// (6.2): the acceleration an RPYT command produces at yaw ψ with thrust gain k_t.
Eigen::Vector3d AccelerationOf(const RpytCommand& command, double yaw, double thrust_gain) {
  return RotationFromEuler({command.roll, command.pitch, yaw}) * Eigen::Vector3d::UnitZ() *
             command.thrust * thrust_gain +
         kGravityVector;
}

TEST(AccelerationController, RpytCommandReproducesTheDesiredAccelerationThrough62) {
  AccelerationControllerConfig config;
  config.thrust_gain = 0.185;
  config.position_gain_xy = 4.0;
  config.velocity_gain_xy = 3.0;
  const AccelerationController controller(config);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> error(-0.3, 0.3), yaw(-3.1, 3.1);
  for (int trial = 0; trial < 200; ++trial) {
    QuadrotorState state;
    state.position = {error(rng), error(rng), 1.0 + error(rng)};
    state.velocity = {error(rng), error(rng), error(rng)};
    state.euler_angles = {0.05, -0.02, yaw(rng)};
    ReferencePoint reference;
    reference.position = {error(rng), error(rng), 1.0};
    reference.acceleration = {error(rng), error(rng), error(rng)};
    reference.yaw = state.yaw() + 0.1;
    const AccelerationControllerOutput out = controller.Compute(state, reference);
    ASSERT_FALSE(out.saturation.any()) << trial;
    EXPECT_TRUE(MatricesNear(AccelerationOf(out.command, state.yaw(), config.thrust_gain),
                             out.desired_acceleration, 1e-9))
        << trial;
    EXPECT_TRUE(MatricesNear(out.commanded_acceleration, out.desired_acceleration, 1e-9));
  }
}

TEST(AccelerationController, DesiredAccelerationIsPdOnTheErrorsPlusFeedForward61) {
  AccelerationControllerConfig config;
  config.position_gain_xy = 2.0;
  config.velocity_gain_xy = 1.5;
  config.position_gain_z = 5.0;
  config.velocity_gain_z = 3.0;
  const AccelerationController controller(config);
  QuadrotorState state;
  state.velocity = {0.1, 0.0, -0.2};
  ReferencePoint reference;
  reference.position = {0.2, -0.1, 0.05};
  reference.acceleration = {0.3, 0.0, 0.1};
  const Eigen::Vector3d expected(2.0 * 0.2 + 1.5 * -0.1 + 0.3, 2.0 * -0.1,
                                 5.0 * 0.05 + 3.0 * 0.2 + 0.1);
  EXPECT_TRUE(
      MatricesNear(controller.Compute(state, reference).desired_acceleration, expected, 1e-12));
}

TEST(AccelerationController, YawRateIsProportionalToTheWrappedYawErrorPlusFeedForward66) {
  AccelerationControllerConfig config;
  config.yaw_gain = 2.0;
  const AccelerationController controller(config);
  QuadrotorState state;
  state.euler_angles.z() = 3.0;
  ReferencePoint reference;
  reference.yaw = -3.0;  // 0.283 rad ahead the short way round
  reference.yaw_rate = 0.1;
  const double expected = 2.0 * (2.0 * std::numbers::pi - 6.0) + 0.1;
  EXPECT_NEAR(controller.Compute(state, reference).command.yaw_rate, expected, 1e-12);
}

TEST(AccelerationController, HoverAtTheReferenceCommandsLevelAttitudeAndGOverThrustGain) {
  AccelerationControllerConfig config;
  config.thrust_gain = 0.2;
  const AccelerationController controller(config);
  QuadrotorState state;
  state.position = {1.0, 2.0, 3.0};
  ReferencePoint reference;
  reference.position = state.position;
  const RpytCommand command = controller.Compute(state, reference).command;
  EXPECT_NEAR(command.roll, 0.0, 1e-15);
  EXPECT_NEAR(command.pitch, 0.0, 1e-15);
  EXPECT_NEAR(command.thrust, kGravity / 0.2, 1e-12);
}

TEST(AccelerationController, PositiveXAccelerationAtZeroYawPitchesNoseDown) {
  // Body z tilted towards +x needs a positive rotation about y (R_Y(θ) e_3 = (sin θ, 0, cos θ)).
  const AccelerationController controller;
  ReferencePoint reference;
  reference.acceleration = {1.0, 0.0, 0.0};
  const RpytCommand command = controller.Compute(QuadrotorState{}, reference).command;
  EXPECT_NEAR(command.pitch, std::atan(1.0 / kGravity), 1e-12);
  EXPECT_NEAR(command.roll, 0.0, 1e-15);
}

TEST(AccelerationController, TiltSaturationKeepsTheVerticalAccelerationAndIsReported) {
  AccelerationControllerConfig config;
  config.max_tilt = 0.2;
  config.max_acceleration = 100.0;
  const AccelerationController controller(config);
  ReferencePoint reference;
  reference.acceleration = {5.0, 0.0, 0.0};
  const AccelerationControllerOutput out = controller.Compute(QuadrotorState{}, reference);
  EXPECT_TRUE(out.saturation.tilt);
  EXPECT_FALSE(out.saturation.thrust);
  EXPECT_NEAR(out.command.pitch, 0.2, 1e-12);
  EXPECT_NEAR(out.commanded_acceleration.z(), 0.0, 1e-9);
  EXPECT_NEAR(out.commanded_acceleration.x(), kGravity * std::tan(0.2), 1e-9);
}

TEST(AccelerationController, AccelerationNormAndThrustSaturationAreReported) {
  AccelerationControllerConfig config;
  config.max_acceleration = 3.0;
  config.max_thrust = 60.0;
  config.thrust_gain = 0.2;
  const AccelerationController controller(config);
  ReferencePoint reference;
  reference.acceleration = {0.0, 0.0, 8.0};
  const AccelerationControllerOutput out = controller.Compute(QuadrotorState{}, reference);
  EXPECT_TRUE(out.saturation.acceleration);
  EXPECT_TRUE(out.saturation.thrust);  // (9.81 + 3) / 0.2 = 64 > 60
  EXPECT_DOUBLE_EQ(out.command.thrust, 60.0);
  EXPECT_NEAR(out.commanded_acceleration.z(), 60.0 * 0.2 - kGravity, 1e-9);
}

TEST(AccelerationController, AttitudeBiasIsAddedToRollAndPitch611) {
  AccelerationController controller;
  ASSERT_TRUE(controller.set_attitude_bias({0.01, -0.02}));
  const RpytCommand command = controller.Compute(QuadrotorState{}, ReferencePoint{}).command;
  EXPECT_NEAR(command.roll, 0.01, 1e-15);
  EXPECT_NEAR(command.pitch, -0.02, 1e-15);
}

TEST(AccelerationController, NonFiniteInputGivesTheHoverCommandNeverNan) {
  AccelerationController controller;
  ASSERT_TRUE(controller.set_thrust_gain(0.25));
  EXPECT_FALSE(controller.set_thrust_gain(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(controller.set_thrust_gain(-1.0));
  EXPECT_FALSE(controller.set_attitude_bias({std::numeric_limits<double>::infinity(), 0.0}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int field = 0; field < 6; ++field) {
    QuadrotorState state;
    ReferencePoint reference;
    switch (field) {
      case 0:
        state.position.x() = nan;
        break;
      case 1:
        state.velocity.z() = inf;
        break;
      case 2:
        state.euler_angles.z() = nan;
        break;
      case 3:
        reference.position.y() = -inf;
        break;
      case 4:
        reference.acceleration.x() = nan;
        break;
      case 5:
        reference.yaw = nan;
        break;
    }
    const AccelerationControllerOutput out = controller.Compute(state, reference);
    EXPECT_FALSE(out.input_valid) << field;
    EXPECT_TRUE(AllFinite(out.command)) << field;
    EXPECT_DOUBLE_EQ(out.command.thrust, kGravity / 0.25) << field;
    EXPECT_DOUBLE_EQ(out.command.roll, 0.0);
    EXPECT_DOUBLE_EQ(out.command.yaw_rate, 0.0);
  }
}

}  // namespace
}  // namespace sortie::controllers
