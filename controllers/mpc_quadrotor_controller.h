// The MPC trajectory tracker of §6.3.2 behind the same interface as AccelerationController:
// state + reference -> roll/pitch/yaw-rate/thrust command + status, so the robot system can
// select either for a trajectory-tracking behaviour.
//
// Each Compute() solves the tracking problem (3.10)-(3.13) over N stages of h on the discrete
// closed-loop model (4.1)/§4.1.3.1 (MpcQuadrotorModel) by Stagewise Newton (or first-order DDP)
// iterated to convergence within a bounded iteration budget (MpcController), and sends the first
// stage: the commanded roll and pitch ξ_c,1 after one step of the optimal Euler-rate command, the
// commanded yaw rate, and the thrust u_t. The commanded angles are part of the model state, so the
// controller remembers what it sent (the autopilot's set point); Reset() re-seeds them from the
// measured attitude.
//
// Bad input (non-finite state, reference or time) or a diverging solve: status kCritical with the
// reason, and a finite safe command — the last feasible plan for up to hold_time, then level hover
// (zero roll/pitch/yaw rate, thrust g / k_t). Nothing throws.
#pragma once

#include <Eigen/Core>

#include "controllers/ddp_solver.h"
#include "controllers/mpc_controller.h"
#include "controllers/mpc_quadrotor_model.h"
#include "controllers/reference_trajectory.h"
#include "controllers/types.h"

namespace sortie::controllers {

struct MpcQuadrotorControllerConfig {
  // The prediction model. The RPYT autopilot receives roll and pitch as angle steps, so only the
  // yaw rate is fed forward (c = (0, 0, 1), see MpcQuadrotorModel).
  MpcQuadrotorParameters model = [] {
    MpcQuadrotorParameters parameters;
    parameters.command_rate_feedforward = Eigen::Vector3d(0.0, 0.0, 1.0);
    return parameters;
  }();
  // N stages of h: the MPC of §6.3.2 runs at 100 Hz, so h = 0.01 s is both the model's step and
  // the control period (one solve per tick); N = 100 is a 1 s horizon (the framework of §4.1.4.4
  // used N = 100 at 50 Hz).
  int horizon = 100;
  double time_step = 0.01;  // h, s; also the expected control period
  // Iteration budget per tick: iterations continue on the shifted warm start until the solver's
  // convergence test (DdpConfig, cost decrease or Newton-step norm) holds or the budget is spent.
  // On the shipped problems a solve converges after one Newton step (two backward passes).
  int iterations_per_tick = 10;
  // Stagewise Newton (§3.3.4, the thesis's solver): the backward pass adds the dynamics'
  // second-order terms; false gives first-order (Gauss-Newton) DDP.
  bool stagewise_newton = true;

  // Diagonal weights of (3.12); the terminal weights (3.13) are terminal_factor times these.
  double position_weight = 20.0;
  double velocity_weight = 2.0;
  double tilt_weight = 1.0;  // roll and pitch towards the reference's feed-forward attitude
  double yaw_weight = 10.0;
  double euler_rate_weight = 0.1;
  double command_weight = 1.0;   // commanded roll and pitch
  double thrust_weight = 0.005;  // per normalised unit squared
  double euler_rate_command_weight = 0.5;
  double terminal_factor = 10.0;

  double min_thrust = 5.0;              // normalised
  double max_thrust = 95.0;             // normalised
  double max_euler_rate_command = 3.0;  // rad/s, box on the commanded roll and pitch rates
  double max_yaw_rate = 1.5;            // rad/s
  double hold_time = 0.5;               // s
};

struct MpcQuadrotorControllerOutput {
  RpytCommand command;
  ControllerStatus status = ControllerStatus::kActive;  // kActive or kCritical (latched by caller)
  CriticalReason reason = CriticalReason::kNone;
  bool input_valid = true;  // false: non-finite state/reference, a safe command was sent
  bool saturated = false;   // a control of the first stage sits on its box
  bool held_plan = false;   // the command replays the last feasible plan
  DdpResult solver;         // this tick's solve: status, iterations, cost history
};

class MpcQuadrotorController {
 public:
  explicit MpcQuadrotorController(MpcQuadrotorControllerConfig config = {});

  // reference_time: s since the reference started (ReferenceTrajectory::Evaluate's argument);
  // the horizon samples reference_time + k h. Call once per control period.
  MpcQuadrotorControllerOutput Compute(const QuadrotorState& state,
                                       const ReferenceTrajectory& reference, double reference_time);

  // The level-hover command for the current thrust gain.
  RpytCommand HoverCommand() const;

  // Forgets the warm start and the remembered attitude set point (e.g. on a new reference).
  void Reset();

  // k_t from ThrustGainEstimator; returns false (keeps the old gain) unless finite and > 0.
  bool set_thrust_gain(double thrust_gain);
  double thrust_gain() const { return model_.parameters().thrust_gain; }
  // (δ_φ, δ_θ) of (6.11), added to the commanded roll and pitch; false if non-finite.
  bool set_attitude_bias(const Eigen::Vector2d& roll_pitch_bias);
  // a_e of (4.1), an estimated external acceleration in W (m/s^2) the predictions include, e.g.
  // from an integral of the tracking error; false (keeps the old value) if non-finite.
  bool set_external_acceleration(const Eigen::Vector3d& acceleration);

  const MpcQuadrotorControllerConfig& config() const { return config_; }
  const MpcQuadrotorModel& model() const { return model_; }
  const MpcController& mpc() const { return mpc_; }

  // The MPC weights and solver settings this configuration produces.
  static MpcControllerConfig MakeMpcConfig(const MpcQuadrotorControllerConfig& config);

 private:
  Eigen::VectorXd HoverControl() const;

  MpcQuadrotorControllerConfig config_;
  MpcQuadrotorModel model_;
  MpcController mpc_;
  Eigen::Vector2d attitude_bias_ = Eigen::Vector2d::Zero();
  bool has_set_point_ = false;
  Eigen::Vector3d commanded_euler_ = Eigen::Vector3d::Zero();  // ξ_c the autopilot holds
  Eigen::VectorXd state_;
  Eigen::VectorXd desired_state_;
  Eigen::VectorXd desired_control_;
};

}  // namespace sortie::controllers
