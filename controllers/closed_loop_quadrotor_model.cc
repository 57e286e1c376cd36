#include "controllers/closed_loop_quadrotor_model.h"

#include <algorithm>
#include <cmath>

namespace sortie::controllers {

ClosedLoopQuadrotorModel::ClosedLoopQuadrotorModel(ClosedLoopQuadrotorModelConfig config)
    : config_(config) {
  last_command_.thrust = kGravity / config_.thrust_gain;
}

void ClosedLoopQuadrotorModel::Reset(const QuadrotorState& state) {
  position_ = state.position;
  velocity_ = state.velocity;
  euler_ = state.euler_angles;
  euler_.head<2>() -= config_.attitude_sensor_bias;
  euler_rates_ = EulerRatesFromBodyRates(euler_, state.angular_velocity);
  commanded_yaw_ = state.yaw();
  last_command_ = RpytCommand{};
  last_command_.thrust = kGravity / config_.thrust_gain;
  time_ = 0.0;
}

ClosedLoopQuadrotorModel::Vector13d ClosedLoopQuadrotorModel::Pack() const {
  Vector13d x;
  x << position_, velocity_, euler_, euler_rates_, commanded_yaw_;
  return x;
}

void ClosedLoopQuadrotorModel::Unpack(const Vector13d& x) {
  position_ = x.segment<3>(0);
  velocity_ = x.segment<3>(3);
  euler_ = x.segment<3>(6);
  euler_rates_ = x.segment<3>(9);
  commanded_yaw_ = x(12);
}

ClosedLoopQuadrotorModel::Vector13d ClosedLoopQuadrotorModel::Derivative(
    const Vector13d& x, const RpytCommand& command) const {
  const Eigen::Vector3d xi = x.segment<3>(6);
  const Eigen::Vector3d xi_dot = x.segment<3>(9);
  const Eigen::Vector3d xi_c(command.roll, command.pitch, x(12));
  const Eigen::Vector3d xi_c_dot(0.0, 0.0, command.yaw_rate);
  Eigen::Vector3d xi_m = xi;
  xi_m.head<2>() += config_.attitude_sensor_bias;

  Vector13d dx;
  dx.segment<3>(0) = x.segment<3>(3);
  dx.segment<3>(3) = kGravityVector + config_.external_acceleration +
                     config_.thrust_gain * RotationFromEuler(xi) * Eigen::Vector3d::UnitZ() *
                         command.thrust;  // (4.1)
  dx.segment<3>(6) = xi_dot;
  dx.segment<3>(9) = -config_.attitude_stiffness.cwiseProduct(xi_m - xi_c) -
                     config_.attitude_damping.cwiseProduct(xi_dot - xi_c_dot) +
                     config_.external_angular_acceleration;  // (4.1)
  dx(12) = command.yaw_rate;
  return dx;
}

void ClosedLoopQuadrotorModel::Step(const RpytCommand& command, double duration) {
  RpytCommand held = command;
  if (!AllFinite(command)) {
    held = RpytCommand{};
    held.thrust = last_command_.thrust;
  }
  held.thrust = std::clamp(held.thrust, 0.0, config_.max_thrust);
  last_command_ = held;
  if (!(duration > 0.0)) return;

  const int steps =
      std::max(1, static_cast<int>(std::ceil(duration / config_.integration_step - 1e-9)));
  const double h = duration / steps;
  Vector13d x = Pack();
  for (int i = 0; i < steps; ++i) {
    const Vector13d k1 = Derivative(x, held);
    const Vector13d k2 = Derivative(x + 0.5 * h * k1, held);
    const Vector13d k3 = Derivative(x + 0.5 * h * k2, held);
    const Vector13d k4 = Derivative(x + h * k3, held);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  Unpack(x);
  time_ += duration;
}

QuadrotorState ClosedLoopQuadrotorModel::state() const {
  QuadrotorState s;
  s.position = position_;
  s.velocity = velocity_;
  s.euler_angles = euler_;
  s.euler_angles.head<2>() += config_.attitude_sensor_bias;
  s.euler_angles.z() = WrapAngle(euler_.z());
  s.angular_velocity = BodyRatesFromEulerRates(euler_, euler_rates_);
  return s;
}

Eigen::Vector3d ClosedLoopQuadrotorModel::acceleration() const {
  return Derivative(Pack(), last_command_).segment<3>(3);
}

Eigen::Vector3d ClosedLoopQuadrotorModel::body_acceleration() const {
  return RotationFromEuler(state().euler_angles).transpose() * acceleration();
}

}  // namespace sortie::controllers
