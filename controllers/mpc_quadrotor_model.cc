#include "controllers/mpc_quadrotor_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "base/check.h"

namespace sortie::controllers {

ThrustDirection EvaluateThrustDirection(const Eigen::Vector3d& euler) {
  const double sf = std::sin(euler.x()), cf = std::cos(euler.x());  // roll φ
  const double st = std::sin(euler.y()), ct = std::cos(euler.y());  // pitch θ
  const double sp = std::sin(euler.z()), cp = std::cos(euler.z());  // yaw ψ
  ThrustDirection z;
  // R_Z(ψ) R_Y(θ) R_X(φ) e_3.
  z.value << cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf;
  z.jacobian << -cp * st * sf + sp * cf, cp * ct * cf, -sp * st * cf + cp * sf,  //
      -sp * st * sf - cp * cf, sp * ct * cf, cp * st * cf + sp * sf,             //
      -ct * sf, -st * cf, 0.0;
  // Order of each Hessian: (φ, θ, ψ).
  z.hessian[0] << -z.value.x(), -cp * ct * sf, sp * st * sf + cp * cf,  //
      -cp * ct * sf, -cp * st * cf, -sp * ct * cf,                      //
      sp * st * sf + cp * cf, -sp * ct * cf, -z.value.x();
  z.hessian[1] << -z.value.y(), -sp * ct * sf, -cp * st * sf + sp * cf,  //
      -sp * ct * sf, -sp * st * cf, cp * ct * cf,                        //
      -cp * st * sf + sp * cf, cp * ct * cf, -z.value.y();
  z.hessian[2] << -ct * cf, st * sf, 0.0,  //
      st * sf, -ct * cf, 0.0,              //
      0.0, 0.0, 0.0;
  return z;
}

Eigen::Vector2d RollPitchForAcceleration(const Eigen::Vector3d& thrust_acceleration, double yaw) {
  const double norm = thrust_acceleration.norm();
  if (!(norm > 1e-9)) return Eigen::Vector2d::Zero();
  const Eigen::Vector3d a = thrust_acceleration / norm;
  const double s = std::sin(yaw), c = std::cos(yaw);
  const double roll = std::asin(std::clamp(a.x() * s - a.y() * c, -1.0, 1.0));  // (6.4)
  const double pitch = std::atan2(a.x() * c + a.y() * s, a.z());                // (6.5)
  return {roll, pitch};
}

MpcQuadrotorModel::MpcQuadrotorModel(MpcQuadrotorParameters parameters, double time_step)
    : parameters_(parameters), time_step_(time_step) {
  SORTIE_CHECK(time_step > 0.0, "MpcQuadrotorModel: time_step must be positive");
}

void MpcQuadrotorModel::StepBlock(const MpcQuadrotorParameters& parameters, double thrust_gain,
                                  double h, const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& u,
                                  Eigen::Ref<Eigen::VectorXd> next) {
  const Eigen::Vector3d euler = x.segment<3>(kEuler);
  const Eigen::Vector3d euler_rate = x.segment<3>(kEulerRate);
  const Eigen::Vector3d rate_command = u.segment<3>(kEulerRateCommand);
  const Eigen::Vector3d command_next = x.segment<3>(kEulerCommand) + h * rate_command;  // (4.1)
  const Eigen::Vector3d euler_acceleration =
      -parameters.attitude_stiffness.cwiseProduct(euler - command_next) -
      parameters.attitude_damping.cwiseProduct(
          euler_rate - parameters.command_rate_feedforward.cwiseProduct(rate_command)) +
      parameters.external_angular_acceleration;  // (4.1)
  const Eigen::Vector3d euler_rate_next = euler_rate + h * euler_acceleration;
  const Eigen::Vector3d acceleration =
      kGravityVector + parameters.external_acceleration +
      thrust_gain * u(kThrust) * EvaluateThrustDirection(euler).value;  // (4.1)
  const Eigen::Vector3d velocity = x.segment<3>(kVelocity);
  const Eigen::Vector3d velocity_next = velocity + h * acceleration;
  next.segment<3>(kPosition) = x.segment<3>(kPosition) + 0.5 * h * (velocity + velocity_next);
  next.segment<3>(kEuler) = euler + 0.5 * h * (euler_rate + euler_rate_next);
  next.segment<3>(kVelocity) = velocity_next;
  next.segment<3>(kEulerRate) = euler_rate_next;
  next.segment<3>(kEulerCommand) = command_next;
}

void MpcQuadrotorModel::LinearizeBlock(const MpcQuadrotorParameters& parameters, double thrust_gain,
                                       double h, const Eigen::Ref<const Eigen::VectorXd>& x,
                                       const Eigen::Ref<const Eigen::VectorXd>& u,
                                       Eigen::Ref<Eigen::MatrixXd> a, Eigen::Ref<Eigen::MatrixXd> b,
                                       Eigen::Vector<double, kStateDim>* thrust_gain_column) {
  a.setZero();
  b.setZero();
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d kp = parameters.attitude_stiffness.asDiagonal();
  const Eigen::Matrix3d kd = parameters.attitude_damping.asDiagonal();
  const Eigen::Matrix3d kd_c =
      parameters.attitude_damping.cwiseProduct(parameters.command_rate_feedforward).asDiagonal();
  const ThrustDirection z = EvaluateThrustDirection(x.segment<3>(kEuler));
  const double thrust = u(kThrust);

  // ξ̇' = ξ̇ + h (-k_p (ξ - ξ_c - h ξ̇_c) - k_d (ξ̇ - c ξ̇_c) + α_e)
  const Eigen::Matrix3d rate_by_euler = -h * kp;
  const Eigen::Matrix3d rate_by_rate = identity - h * kd;
  const Eigen::Matrix3d rate_by_command = h * kp;
  const Eigen::Matrix3d rate_by_rate_command = h * h * kp + h * kd_c;
  a.block<3, 3>(kEulerRate, kEuler) = rate_by_euler;
  a.block<3, 3>(kEulerRate, kEulerRate) = rate_by_rate;
  a.block<3, 3>(kEulerRate, kEulerCommand) = rate_by_command;
  b.block<3, 3>(kEulerRate, kEulerRateCommand) = rate_by_rate_command;
  // ξ' = ξ + h/2 (ξ̇ + ξ̇')
  a.block<3, 3>(kEuler, kEuler) = identity + 0.5 * h * rate_by_euler;
  a.block<3, 3>(kEuler, kEulerRate) = 0.5 * h * (identity + rate_by_rate);
  a.block<3, 3>(kEuler, kEulerCommand) = 0.5 * h * rate_by_command;
  b.block<3, 3>(kEuler, kEulerRateCommand) = 0.5 * h * rate_by_rate_command;
  // ξ_c' = ξ_c + h ξ̇_c
  a.block<3, 3>(kEulerCommand, kEulerCommand) = identity;
  b.block<3, 3>(kEulerCommand, kEulerRateCommand) = h * identity;
  // v' = v + h (g + a_e + k_t z(ξ) u_t),  p' = p + h v + h^2/2 (g + a_e + k_t z(ξ) u_t)
  a.block<3, 3>(kVelocity, kVelocity) = identity;
  a.block<3, 3>(kVelocity, kEuler) = h * thrust_gain * thrust * z.jacobian;
  b.block<3, 1>(kVelocity, kThrust) = h * thrust_gain * z.value;
  a.block<3, 3>(kPosition, kPosition) = identity;
  a.block<3, 3>(kPosition, kVelocity) = h * identity;
  a.block<3, 3>(kPosition, kEuler) = 0.5 * h * h * thrust_gain * thrust * z.jacobian;
  b.block<3, 1>(kPosition, kThrust) = 0.5 * h * h * thrust_gain * z.value;
  if (thrust_gain_column != nullptr) {
    thrust_gain_column->setZero();
    thrust_gain_column->segment<3>(kVelocity) = h * thrust * z.value;
    thrust_gain_column->segment<3>(kPosition) = 0.5 * h * h * thrust * z.value;
  }
}

void MpcQuadrotorModel::Step(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                             Eigen::VectorXd* next) const {
  StepBlock(parameters_, parameters_.thrust_gain, time_step_, x, u, *next);
}

void MpcQuadrotorModel::Linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                  Eigen::MatrixXd* a, Eigen::MatrixXd* b) const {
  LinearizeBlock(parameters_, parameters_.thrust_gain, time_step_, x, u, *a, *b, nullptr);
}

// Σ_i λ_i ∇² f_i: only p' and v' are nonlinear, through k_t u_t z(ξ) with weights
// w = k_t (h λ_v + h^2/2 λ_p).
bool MpcQuadrotorModel::SecondOrderTerms(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                         const Eigen::VectorXd& lambda, Eigen::MatrixXd* fxx,
                                         Eigen::MatrixXd* fux, Eigen::MatrixXd* fuu) const {
  const double h = time_step_;
  const ThrustDirection z = EvaluateThrustDirection(x.segment<3>(kEuler));
  const Eigen::Vector3d w = parameters_.thrust_gain * (h * lambda.segment<3>(kVelocity) +
                                                       0.5 * h * h * lambda.segment<3>(kPosition));
  fxx->setZero();
  fux->setZero();
  fuu->setZero();
  fxx->block<3, 3>(kEuler, kEuler) =
      u(kThrust) * (w.x() * z.hessian[0] + w.y() * z.hessian[1] + w.z() * z.hessian[2]);
  fux->block<1, 3>(kThrust, kEuler) = (z.jacobian.transpose() * w).transpose();
  return true;
}

void MpcQuadrotorModel::DesiredState(const ReferencePoint& reference, Eigen::VectorXd* state,
                                     Eigen::VectorXd* control) const {
  const Eigen::Vector3d thrust_acceleration =
      reference.acceleration - kGravityVector - parameters_.external_acceleration;
  const Eigen::Vector2d roll_pitch = RollPitchForAcceleration(thrust_acceleration, reference.yaw);
  const Eigen::Vector3d euler(roll_pitch.x(), roll_pitch.y(), reference.yaw);
  state->setZero(kStateDim);
  state->segment<3>(kPosition) = reference.position;
  state->segment<3>(kEuler) = euler;
  state->segment<3>(kVelocity) = reference.velocity;
  state->segment<3>(kEulerRate) = Eigen::Vector3d(0.0, 0.0, reference.yaw_rate);
  state->segment<3>(kEulerCommand) = euler;
  control->setZero(kControlDim);
  (*control)(kThrust) = thrust_acceleration.norm() / parameters_.thrust_gain;
  (*control)(kEulerRateCommand + 2) = reference.yaw_rate;
}

}  // namespace sortie::controllers
