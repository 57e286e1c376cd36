#include "controllers/mpc_aerial_manipulator_model.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "base/check.h"

namespace sortie::controllers {

MpcAerialManipulatorModel::MpcAerialManipulatorModel(MpcAerialManipulatorParameters parameters,
                                                     double time_step)
    : parameters_(parameters), time_step_(time_step) {
  SORTIE_CHECK(time_step > 0.0, "MpcAerialManipulatorModel: time_step must be positive");
}

void MpcAerialManipulatorModel::Step(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                     Eigen::VectorXd* next) const {
  const double h = time_step_;
  const double thrust_gain = x(kThrustGain);
  MpcQuadrotorModel::StepBlock(parameters_.quadrotor, thrust_gain, h, x, u,
                               next->head<MpcQuadrotorModel::kStateDim>());
  const Eigen::Vector2d joint = x.segment<2>(kJoint);
  const Eigen::Vector2d joint_rate = x.segment<2>(kJointRate);
  const Eigen::Vector2d rate_command = u.segment<2>(kJointRateCommand);
  const Eigen::Vector2d command_next = x.segment<2>(kJointCommand) + h * rate_command;
  const Eigen::Vector2d joint_acceleration =
      -parameters_.joint_stiffness.cwiseProduct(joint - command_next) -
      parameters_.joint_damping.cwiseProduct(joint_rate - rate_command);             // (5.5)
  const Eigen::Vector2d joint_rate_next = (joint_rate + h * joint_acceleration)      // (5.6)
                                              .cwiseMin(parameters_.joint_rate_max)  // (5.7)
                                              .cwiseMax(-parameters_.joint_rate_max);
  next->segment<2>(kJoint) = joint + 0.5 * h * (joint_rate_next + joint_rate);  // (5.8)
  next->segment<2>(kJointRate) = joint_rate_next;
  next->segment<2>(kJointCommand) = command_next;
  (*next)(kThrustGain) = thrust_gain;
}

void MpcAerialManipulatorModel::Linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                          Eigen::MatrixXd* a, Eigen::MatrixXd* b) const {
  const double h = time_step_;
  constexpr int kQuad = MpcQuadrotorModel::kStateDim;
  a->setZero();
  b->setZero();
  Eigen::Vector<double, kQuad> thrust_gain_column;
  MpcQuadrotorModel::LinearizeBlock(
      parameters_.quadrotor, x(kThrustGain), h, x, u, a->topLeftCorner(kQuad, kQuad),
      b->topLeftCorner(kQuad, MpcQuadrotorModel::kControlDim), &thrust_gain_column);
  a->block<kQuad, 1>(0, kThrustGain) = thrust_gain_column;
  (*a)(kThrustGain, kThrustGain) = 1.0;

  // Arm, per joint: raw = ṙ + h r̈ and ṙ' = clamp(raw) with slope s ∈ {0, 1}.
  for (int j = 0; j < 2; ++j) {
    const double kp = parameters_.joint_stiffness(j);
    const double kd = parameters_.joint_damping(j);
    const double joint = x(kJoint + j);
    const double joint_rate = x(kJointRate + j);
    const double rate_command = u(kJointRateCommand + j);
    const double command_next = x(kJointCommand + j) + h * rate_command;
    const double raw =
        joint_rate + h * (-kp * (joint - command_next) - kd * (joint_rate - rate_command));
    const double limit = parameters_.joint_rate_max(j);
    const double s = (raw > limit || raw < -limit) ? 0.0 : 1.0;
    const double rate_by_joint = -s * h * kp;
    const double rate_by_rate = s * (1.0 - h * kd);
    const double rate_by_command = s * h * kp;
    const double rate_by_rate_command = s * (h * h * kp + h * kd);
    const int r = kJoint + j, rd = kJointRate + j, rc = kJointCommand + j;
    const int uc = kJointRateCommand + j;
    (*a)(rd, r) = rate_by_joint;
    (*a)(rd, rd) = rate_by_rate;
    (*a)(rd, rc) = rate_by_command;
    (*b)(rd, uc) = rate_by_rate_command;
    (*a)(r, r) = 1.0 + 0.5 * h * rate_by_joint;
    (*a)(r, rd) = 0.5 * h * (1.0 + rate_by_rate);
    (*a)(r, rc) = 0.5 * h * rate_by_command;
    (*b)(r, uc) = 0.5 * h * rate_by_rate_command;
    (*a)(rc, rc) = 1.0;
    (*b)(rc, uc) = h;
  }
}

// Σ_i λ_i ∇² f_i: the nonlinear term is k_t a_d z(ξ) in p' and v' (the arm is piecewise linear),
// weighted by w = h λ_v + h^2/2 λ_p.
bool MpcAerialManipulatorModel::SecondOrderTerms(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                                 const Eigen::VectorXd& lambda,
                                                 Eigen::MatrixXd* fxx, Eigen::MatrixXd* fux,
                                                 Eigen::MatrixXd* fuu) const {
  const double h = time_step_;
  const ThrustDirection z = EvaluateThrustDirection(x.segment<3>(kEuler));
  const Eigen::Vector3d w =
      h * lambda.segment<3>(kVelocity) + 0.5 * h * h * lambda.segment<3>(kPosition);
  const double thrust_gain = x(kThrustGain);
  const double thrust = u(kThrust);
  const Eigen::Vector3d zw = z.jacobian.transpose() * w;
  fxx->setZero();
  fux->setZero();
  fuu->setZero();
  fxx->block<3, 3>(kEuler, kEuler) =
      thrust_gain * thrust * (w.x() * z.hessian[0] + w.y() * z.hessian[1] + w.z() * z.hessian[2]);
  fxx->block<3, 1>(kEuler, kThrustGain) = thrust * zw;
  fxx->block<1, 3>(kThrustGain, kEuler) = thrust * zw.transpose();
  fux->block<1, 3>(kThrust, kEuler) = thrust_gain * zw.transpose();
  (*fux)(kThrust, kThrustGain) = z.value.dot(w);
  return true;
}

void MpcAerialManipulatorModel::DesiredState(const ReferencePoint& reference,
                                             const Eigen::Vector2d& joint_angles,
                                             double thrust_gain, Eigen::VectorXd* state,
                                             Eigen::VectorXd* control) const {
  MpcQuadrotorParameters quadrotor = parameters_.quadrotor;
  if (thrust_gain > 0.0) quadrotor.thrust_gain = thrust_gain;
  const MpcQuadrotorModel quadrotor_model(quadrotor, time_step_);
  Eigen::VectorXd quadrotor_state(MpcQuadrotorModel::kStateDim);
  Eigen::VectorXd quadrotor_control(MpcQuadrotorModel::kControlDim);
  quadrotor_model.DesiredState(reference, &quadrotor_state, &quadrotor_control);
  state->setZero(kStateDim);
  state->head<MpcQuadrotorModel::kStateDim>() = quadrotor_state;
  state->segment<2>(kJoint) = joint_angles;
  state->segment<2>(kJointCommand) = joint_angles;
  (*state)(kThrustGain) = quadrotor.thrust_gain;
  control->setZero(kControlDim);
  control->head<MpcQuadrotorModel::kControlDim>() = quadrotor_control;
}

}  // namespace sortie::controllers
