#include "hw/sim/attitude_loop.h"

#include <gtest/gtest.h>

#include <cmath>

#include "controllers/closed_loop_quadrotor_model.h"

namespace sortie::hw::sim {
namespace {

TEST(AttitudeLoopTest, DefaultGainsAreThoseOfTheClosedLoopModel) {
  const controllers::ClosedLoopQuadrotorModelConfig model;
  const AttitudeLoopConfig loop;
  EXPECT_EQ(loop.stiffness, model.attitude_stiffness);
  EXPECT_EQ(loop.damping, model.attitude_damping);
}

TEST(AttitudeLoopTest, RollStepFollowsTheSecondOrderResponseOfEquation41) {
  AttitudeLoopConfig config;
  config.integral.setZero();  // pure (4.1)
  AttitudeLoop loop(config);
  loop.Reset(0.0);
  controllers::ClosedLoopQuadrotorModel model;
  model.Reset(controllers::QuadrotorState{});
  Eigen::Vector3d euler = Eigen::Vector3d::Zero(), rates = Eigen::Vector3d::Zero();
  const double dt = 1e-4;
  controllers::RpytCommand command;
  command.roll = 0.2;
  command.thrust = 49.0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d acceleration = loop.Update(euler, rates, 0.2, 0.0, 0.0, dt);
    rates += acceleration * dt;
    euler += rates * dt;
  }
  model.Step(command, 0.5);
  EXPECT_NEAR(euler.x(), model.true_euler_angles().x(), 2e-3);
}

TEST(AttitudeLoopTest, YawRateCommandIsIntegratedIntoTheCommandedYaw) {
  AttitudeLoop loop;
  loop.Reset(0.5);
  for (int i = 0; i < 100; ++i)
    loop.Update(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0, 0, 1.0, 0.01);
  EXPECT_NEAR(loop.commanded_yaw(), 1.5, 1e-9);
}

TEST(AttitudeLoopTest, TiltCommandIsClamped) {
  AttitudeLoopConfig config;
  config.integral.setZero();
  AttitudeLoop loop(config);
  const Eigen::Vector3d at_limit(config.max_tilt, 0, 0);
  const Eigen::Vector3d a = loop.Update(at_limit, Eigen::Vector3d::Zero(), 2.0, 0.0, 0.0, 1e-3);
  EXPECT_NEAR(a.x(), 0.0, 1e-12);
}

TEST(AttitudeLoopTest, BodyTorqueProducesTheRequestedEulerAcceleration) {
  // Integrate rigid-body dynamics under the torque and compare the Euler acceleration.
  const Eigen::Vector3d inertia(0.06, 0.07, 0.10);
  const Eigen::Vector3d euler(0.2, -0.15, 0.7), euler_rates(0.3, -0.4, 0.5);
  const Eigen::Vector3d wanted(1.0, -2.0, 0.5);
  const Eigen::Vector3d torque = AttitudeLoop::BodyTorque(inertia, euler, euler_rates, wanted);
  const Eigen::Vector3d omega = controllers::BodyRatesFromEulerRates(euler, euler_rates);
  // Euler's equations: I ω̇ = τ − ω × I ω.
  const Eigen::Vector3d omega_dot =
      (torque - omega.cross(inertia.cwiseProduct(omega))).cwiseQuotient(inertia);
  const double h = 1e-6;
  const Eigen::Vector3d euler_next = euler + h * euler_rates;
  const Eigen::Vector3d rates_next =
      controllers::EulerRatesFromBodyRates(euler_next, omega + h * omega_dot);
  EXPECT_LT(((rates_next - euler_rates) / h - wanted).norm(), 1e-4);
}

}  // namespace
}  // namespace sortie::hw::sim
