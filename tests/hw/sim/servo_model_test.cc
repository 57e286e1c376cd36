#include "hw/sim/servo_model.h"

#include <gtest/gtest.h>

namespace sortie::hw::sim {
namespace {

TEST(ServoModelTest, PositionModeReachesTheTargetAtTheSpeedLimit) {
  ServoModel servo;
  servo.CommandPosition(1.4);
  double angle = 0.0, t = 0.0;
  const double dt = 1e-3;
  double max_rate = 0.0;
  while (!servo.AtTarget(angle) && t < 10.0) {
    const double rate = servo.Rate(angle);
    max_rate = std::max(max_rate, std::abs(rate));
    angle += rate * dt;
    t += dt;
  }
  EXPECT_NEAR(max_rate, 0.7, 1e-12);
  // 1.4 rad at 0.7 rad/s is 2 s, plus the proportional tail.
  EXPECT_GT(t, 2.0);
  EXPECT_LT(t, 2.5);
  EXPECT_NEAR(angle, 1.4, 0.02);
}

TEST(ServoModelTest, VelocityCommandIsClampedAndStopsAtTheJointLimit) {
  ServoModelConfig config;
  config.max_angle = 1.0;
  ServoModel servo(config);
  servo.CommandVelocity(3.0);
  EXPECT_DOUBLE_EQ(servo.Rate(0.0), 0.7);
  EXPECT_DOUBLE_EQ(servo.Rate(1.0), 0.0);
  servo.CommandVelocity(-3.0);
  EXPECT_DOUBLE_EQ(servo.Rate(1.0), -0.7);
  EXPECT_FALSE(servo.AtTarget(0.0));  // velocity mode has no target
}

TEST(ServoModelTest, TargetsAreClampedToTheJointLimits) {
  ServoModelConfig config;
  config.min_angle = -0.5;
  ServoModel servo(config);
  servo.CommandPosition(-2.0);
  EXPECT_DOUBLE_EQ(servo.target(), -0.5);
}

}  // namespace
}  // namespace sortie::hw::sim
