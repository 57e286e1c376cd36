#include "controllers/mpc_quadrotor_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sortie::controllers {
namespace {

using Model = MpcQuadrotorModel;

}  // namespace

MpcControllerConfig MpcQuadrotorController::MakeMpcConfig(
    const MpcQuadrotorControllerConfig& config) {
  MpcControllerConfig mpc;
  mpc.horizon = config.horizon;
  mpc.time_step = config.time_step;
  mpc.solver.max_iterations = config.iterations_per_tick;
  mpc.solver.use_second_order_dynamics = config.stagewise_newton;
  mpc.solver.control_lower = Eigen::Vector4d(config.min_thrust, -config.max_euler_rate_command,
                                             -config.max_euler_rate_command, -config.max_yaw_rate);
  mpc.solver.control_upper = Eigen::Vector4d(config.max_thrust, config.max_euler_rate_command,
                                             config.max_euler_rate_command, config.max_yaw_rate);

  Eigen::VectorXd state = Eigen::VectorXd::Zero(Model::kStateDim);
  state.segment<3>(Model::kPosition).setConstant(config.position_weight);
  state.segment<2>(Model::kEuler).setConstant(config.tilt_weight);
  state(Model::kEuler + 2) = config.yaw_weight;
  state.segment<3>(Model::kVelocity).setConstant(config.velocity_weight);
  state.segment<3>(Model::kEulerRate).setConstant(config.euler_rate_weight);
  state.segment<2>(Model::kEulerCommand).setConstant(config.command_weight);
  Eigen::VectorXd control(Model::kControlDim);
  control << config.thrust_weight, config.euler_rate_command_weight,
      config.euler_rate_command_weight, config.euler_rate_command_weight;
  mpc.weights.state = state;
  mpc.weights.control = control;
  mpc.weights.terminal = config.terminal_factor * state;
  mpc.angle_indices = {Model::kEuler + 2, Model::kEulerCommand + 2};
  mpc.hold_time = config.hold_time;
  return mpc;
}

MpcQuadrotorController::MpcQuadrotorController(MpcQuadrotorControllerConfig config)
    : config_(config),
      model_(config.model, config.time_step),
      mpc_(model_, MakeMpcConfig(config),
           Eigen::Vector4d(kGravity / config.model.thrust_gain, 0.0, 0.0, 0.0)),
      state_(Eigen::VectorXd::Zero(Model::kStateDim)),
      desired_state_(Eigen::VectorXd::Zero(Model::kStateDim)),
      desired_control_(Eigen::VectorXd::Zero(Model::kControlDim)) {}

Eigen::VectorXd MpcQuadrotorController::HoverControl() const {
  return Eigen::Vector4d(kGravity / model_.parameters().thrust_gain, 0.0, 0.0, 0.0);
}

RpytCommand MpcQuadrotorController::HoverCommand() const {
  RpytCommand command;
  command.thrust = std::clamp(kGravity / model_.parameters().thrust_gain, config_.min_thrust,
                              config_.max_thrust);
  return command;
}

void MpcQuadrotorController::Reset() {
  mpc_.Reset();
  has_set_point_ = false;
}

bool MpcQuadrotorController::set_thrust_gain(double thrust_gain) {
  if (!std::isfinite(thrust_gain) || !(thrust_gain > 0.0)) return false;
  MpcQuadrotorParameters parameters = model_.parameters();
  parameters.thrust_gain = thrust_gain;
  model_.set_parameters(parameters);
  mpc_.set_hover_control(HoverControl());
  return true;
}

bool MpcQuadrotorController::set_external_acceleration(const Eigen::Vector3d& acceleration) {
  if (!acceleration.allFinite()) return false;
  MpcQuadrotorParameters parameters = model_.parameters();
  parameters.external_acceleration = acceleration;
  model_.set_parameters(parameters);
  return true;
}

bool MpcQuadrotorController::set_attitude_bias(const Eigen::Vector2d& roll_pitch_bias) {
  if (!roll_pitch_bias.allFinite()) return false;
  attitude_bias_ = roll_pitch_bias;
  return true;
}

MpcQuadrotorControllerOutput MpcQuadrotorController::Compute(const QuadrotorState& state,
                                                             const ReferenceTrajectory& reference,
                                                             double reference_time) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  MpcQuadrotorControllerOutput output;
  const bool state_finite = AllFinite(state);
  if (state_finite && !has_set_point_) {
    commanded_euler_ = state.euler_angles;
    has_set_point_ = true;
  }

  // x_0 = [p, ξ, v, ξ̇, ξ_c]; the measured yaw is unwrapped next to the commanded yaw so that the
  // model's attitude loop sees the short-way error.
  if (state_finite) {
    Eigen::Vector3d euler = state.euler_angles;
    euler.z() = commanded_euler_.z() + WrapAngle(euler.z() - commanded_euler_.z());
    state_.segment<3>(Model::kPosition) = state.position;
    state_.segment<3>(Model::kEuler) = euler;
    state_.segment<3>(Model::kVelocity) = state.velocity;
    state_.segment<3>(Model::kEulerRate) =
        EulerRatesFromBodyRates(state.euler_angles, state.angular_velocity);
    state_.segment<3>(Model::kEulerCommand) = commanded_euler_;
  } else {
    state_.setConstant(kNaN);
  }

  const MpcStageReference stage_reference = [&](double t, Eigen::VectorXd* x, Eigen::VectorXd* u) {
    const ReferencePoint point = reference.Evaluate(t);
    if (!AllFinite(point)) {
      x->setConstant(kNaN);
      u->setConstant(kNaN);
      return;
    }
    model_.DesiredState(point, x, u);
  };
  const MpcSolution solution = mpc_.Compute(reference_time, state_, stage_reference);

  output.solver = solution.solver;
  output.held_plan = solution.held_plan;
  if (solution.critical) {
    output.status = ControllerStatus::kCritical;
    output.reason = solution.reason;
    output.input_valid = solution.reason != CriticalReason::kNonFiniteInput;
  }
  if (solution.hover) {
    output.command = HoverCommand();
    has_set_point_ = false;
    return output;
  }

  const Eigen::VectorXd& u = solution.control;
  const Eigen::Vector3d command_next = solution.predicted_state.segment<3>(Model::kEulerCommand);
  output.command.roll = command_next.x() + attitude_bias_.x();
  output.command.pitch = command_next.y() + attitude_bias_.y();
  output.command.yaw_rate = u(Model::kEulerRateCommand + 2);
  output.command.thrust = u(Model::kThrust);
  commanded_euler_ = command_next;

  const Eigen::VectorXd& lower = mpc_.solver().config().control_lower;
  const Eigen::VectorXd& upper = mpc_.solver().config().control_upper;
  output.saturated = ((u.array() <= lower.array()) || (u.array() >= upper.array())).any();
  return output;
}

}  // namespace sortie::controllers
