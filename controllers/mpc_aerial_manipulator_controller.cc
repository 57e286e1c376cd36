#include "controllers/mpc_aerial_manipulator_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sortie::controllers {
namespace {

using M = MpcAerialManipulatorModel;

}  // namespace

MpcControllerConfig MpcAerialManipulatorController::MakeMpcConfig(
    const MpcAerialManipulatorControllerConfig& config) {
  // The quadrotor's 15 states and 4 controls, then the arm and k_t.
  const MpcControllerConfig quadrotor = MpcQuadrotorController::MakeMpcConfig(config.quadrotor);
  MpcControllerConfig mpc = quadrotor;
  const int q = MpcQuadrotorModel::kStateDim;
  Eigen::VectorXd state = Eigen::VectorXd::Zero(M::kStateDim);
  state.head(q) = quadrotor.weights.state;
  state.segment<2>(M::kJoint).setConstant(config.joint_weight);
  state.segment<2>(M::kJointRate).setConstant(config.joint_rate_weight);
  // r_d and k_t are not weighted: r_d is free, k_t is constant (5.8).
  Eigen::VectorXd control(M::kControlDim);
  control.head(MpcQuadrotorModel::kControlDim) = quadrotor.weights.control;
  control.segment<2>(M::kJointRateCommand).setConstant(config.joint_rate_command_weight);
  mpc.weights.state = state;
  mpc.weights.control = control;
  mpc.weights.terminal = config.quadrotor.terminal_factor * state;
  Eigen::VectorXd lower(M::kControlDim), upper(M::kControlDim);
  lower << quadrotor.solver.control_lower, -config.max_joint_rate, -config.max_joint_rate;
  upper << quadrotor.solver.control_upper, config.max_joint_rate, config.max_joint_rate;
  mpc.solver.control_lower = lower;
  mpc.solver.control_upper = upper;
  return mpc;
}

MpcAerialManipulatorParameters MpcAerialManipulatorController::Parameters() const {
  MpcAerialManipulatorParameters parameters;
  parameters.quadrotor = config_.quadrotor.model;
  parameters.quadrotor.thrust_gain = thrust_gain_;
  parameters.quadrotor.external_acceleration = external_acceleration_;
  parameters.joint_stiffness = config_.joint_stiffness;
  parameters.joint_damping = config_.joint_damping;
  parameters.joint_rate_max.setConstant(config_.max_joint_rate);
  return parameters;
}

MpcAerialManipulatorController::MpcAerialManipulatorController(
    MpcAerialManipulatorControllerConfig config)
    : config_(config),
      thrust_gain_(config.quadrotor.model.thrust_gain),
      external_acceleration_(config.quadrotor.model.external_acceleration),
      model_(Parameters(), config.quadrotor.time_step),
      mpc_(model_, MakeMpcConfig(config), HoverControl()),
      state_(Eigen::VectorXd::Zero(M::kStateDim)) {}

Eigen::VectorXd MpcAerialManipulatorController::HoverControl() const {
  Eigen::VectorXd hover = Eigen::VectorXd::Zero(M::kControlDim);
  hover(M::kThrust) = kGravity / thrust_gain_;
  return hover;
}

RpytCommand MpcAerialManipulatorController::HoverCommand() const {
  RpytCommand command;
  command.thrust = std::clamp(kGravity / thrust_gain_, config_.quadrotor.min_thrust,
                              config_.quadrotor.max_thrust);
  return command;
}

void MpcAerialManipulatorController::Reset() {
  mpc_.Reset();
  has_set_point_ = false;
}

bool MpcAerialManipulatorController::set_thrust_gain(double thrust_gain) {
  if (!std::isfinite(thrust_gain) || !(thrust_gain > 0.0)) return false;
  thrust_gain_ = thrust_gain;
  model_.set_parameters(Parameters());
  mpc_.set_hover_control(HoverControl());
  return true;
}

bool MpcAerialManipulatorController::set_attitude_bias(const Eigen::Vector2d& roll_pitch_bias) {
  if (!roll_pitch_bias.allFinite()) return false;
  attitude_bias_ = roll_pitch_bias;
  return true;
}

bool MpcAerialManipulatorController::set_external_acceleration(
    const Eigen::Vector3d& acceleration) {
  if (!acceleration.allFinite()) return false;
  external_acceleration_ = acceleration;
  model_.set_parameters(Parameters());
  return true;
}

MpcAerialManipulatorControllerOutput MpcAerialManipulatorController::Compute(
    const QuadrotorState& state, const Eigen::Vector2d& joint_angles,
    const Eigen::Vector2d& joint_rates, const Eigen::Vector2d& joint_goal,
    const ReferenceTrajectory& reference, double reference_time) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  MpcAerialManipulatorControllerOutput output;
  const bool finite = AllFinite(state) && joint_angles.allFinite() && joint_rates.allFinite() &&
                      joint_goal.allFinite();
  if (finite && !has_set_point_) {
    commanded_euler_ = state.euler_angles;
    has_set_point_ = true;
  }
  // x_0 of (5.2); yaw unwrapped next to the commanded yaw as in MpcQuadrotorController.
  if (finite) {
    Eigen::Vector3d euler = state.euler_angles;
    euler.z() = commanded_euler_.z() + WrapAngle(euler.z() - commanded_euler_.z());
    state_.segment<3>(M::kPosition) = state.position;
    state_.segment<3>(M::kEuler) = euler;
    state_.segment<3>(M::kVelocity) = state.velocity;
    state_.segment<3>(M::kEulerRate) =
        EulerRatesFromBodyRates(state.euler_angles, state.angular_velocity);
    state_.segment<3>(M::kEulerCommand) = commanded_euler_;
    state_.segment<2>(M::kJoint) = joint_angles;
    state_.segment<2>(M::kJointRate) = joint_rates;
    // r_d = r: the arm's servos are not driven by this plan (the Cartesian controller drives
    // them), so the plan's joint command starts where the arm is.
    state_.segment<2>(M::kJointCommand) = joint_angles;
    state_(M::kThrustGain) = thrust_gain_;
  } else {
    state_.setConstant(kNaN);
  }

  const MpcStageReference stage_reference = [&](double t, Eigen::VectorXd* x, Eigen::VectorXd* u) {
    const ReferencePoint point = reference.Evaluate(t);
    if (!AllFinite(point) || !joint_goal.allFinite()) {
      x->setConstant(kNaN);
      u->setConstant(kNaN);
      return;
    }
    model_.DesiredState(point, joint_goal, thrust_gain_, x, u);
  };
  const MpcSolution solution = mpc_.Compute(reference_time, state_, stage_reference);

  MpcQuadrotorControllerOutput& vehicle = output.vehicle;
  vehicle.solver = solution.solver;
  vehicle.held_plan = solution.held_plan;
  if (solution.critical) {
    vehicle.status = ControllerStatus::kCritical;
    vehicle.reason = solution.reason;
    vehicle.input_valid = solution.reason != CriticalReason::kNonFiniteInput;
  }
  if (solution.hover) {
    vehicle.command = HoverCommand();
    has_set_point_ = false;
    return output;
  }
  const Eigen::VectorXd& u = solution.control;
  const Eigen::Vector3d command_next = solution.predicted_state.segment<3>(M::kEulerCommand);
  vehicle.command.roll = command_next.x() + attitude_bias_.x();
  vehicle.command.pitch = command_next.y() + attitude_bias_.y();
  vehicle.command.yaw_rate = u(M::kEulerRateCommand + 2);
  vehicle.command.thrust = u(M::kThrust);
  commanded_euler_ = command_next;
  output.joint_rate_command = u.segment<2>(M::kJointRateCommand);
  // Saturation of the vehicle's controls (the arm's are not sent).
  const Eigen::VectorXd& lower = mpc_.solver().config().control_lower;
  const Eigen::VectorXd& upper = mpc_.solver().config().control_upper;
  const int n = MpcQuadrotorModel::kControlDim;
  vehicle.saturated =
      ((u.head(n).array() <= lower.head(n).array()) || (u.head(n).array() >= upper.head(n).array()))
          .any();
  return output;
}

}  // namespace sortie::controllers
