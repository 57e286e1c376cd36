// The MPC tracker of §6.3.2 on the aerial-manipulator model of §5.2.2 ((5.2)-(5.8),
// MpcAerialManipulatorModel) instead of the quadrotor model (4.1): the same interface as
// MpcQuadrotorController (state + reference -> roll/pitch/yaw-rate/thrust command + status), plus
// the arm's measured joints and the joint goal the arm group drives to.
//
// Each Compute() builds x_0 = [p, ξ, v, ξ̇, ξ_c, r, ṙ, r_d, k_t] (5.2) from the vehicle's estimate,
// the measured joints r, ṙ (with r_d = r: the plan's joint commands are not sent, see below) and
// k_t from the thrust-gain estimator, and solves the tracking problem (3.12)-(3.13)
// over N stages of h by Stagewise Newton (or first-order DDP) iterated to the solver's convergence
// test within iterations_per_tick. The desired state holds the arm at rest at the joint goal.
//
// What is sent: the vehicle's first stage, exactly as MpcQuadrotorController does (commanded roll
// and pitch after one step, yaw rate, thrust). The plan's first joint-rate command ṙ_d is reported
// (`joint_rate_command`) but not sent: the arm group's Cartesian controller (§6.5.3.1) drives the
// arm, and a group has one active controller (§6.2.2). The feed-forward model has no arm-to-body
// coupling — in the thesis that is the learned residual δτ of §5.2.2.3, not modelled — so what
// changes the vehicle's commands against the quadrotor model is k_t carried as a state.
//
// Bad input or a diverging solve: kCritical with the reason and a finite safe command (the last
// feasible plan for hold_time, then level hover), as MpcQuadrotorController. Nothing throws.
#pragma once

#include <Eigen/Core>

#include "controllers/ddp_solver.h"
#include "controllers/mpc_aerial_manipulator_model.h"
#include "controllers/mpc_controller.h"
#include "controllers/mpc_quadrotor_controller.h"
#include "controllers/reference_trajectory.h"
#include "controllers/types.h"

namespace sortie::controllers {

struct MpcAerialManipulatorControllerConfig {
  // The vehicle part: horizon, h, iteration budget, Stagewise Newton, weights and limits as the
  // quadrotor MPC (MpcQuadrotorControllerConfig; its `model` gives k_p, k_d, c and the nominal
  // k_t).
  MpcQuadrotorControllerConfig quadrotor;
  Eigen::Vector2d joint_stiffness{16.0, 16.0};  // k_pr of (5.5), 1/s^2
  Eigen::Vector2d joint_damping{8.0, 8.0};      // k_dr of (5.5), 1/s
  double max_joint_rate = 0.7;                  // ṙ_max of (5.7) and the box on ṙ_d, rad/s
  double joint_weight = 10.0;                   // r towards the joint goal
  double joint_rate_weight = 0.5;               // ṙ towards rest
  double joint_rate_command_weight = 0.5;       // ṙ_d
};

struct MpcAerialManipulatorControllerOutput {
  MpcQuadrotorControllerOutput vehicle;  // the command sent to the autopilot, status, solve
  Eigen::Vector2d joint_rate_command = Eigen::Vector2d::Zero();  // ṙ_d of the first stage, rad/s
};

class MpcAerialManipulatorController {
 public:
  explicit MpcAerialManipulatorController(MpcAerialManipulatorControllerConfig config = {});

  // joint_angles, joint_rates: the arm's measured r, ṙ (rad, rad/s); joint_goal: where the arm
  // group drives it (rad). reference_time as MpcQuadrotorController::Compute. Call once per h.
  MpcAerialManipulatorControllerOutput Compute(const QuadrotorState& state,
                                               const Eigen::Vector2d& joint_angles,
                                               const Eigen::Vector2d& joint_rates,
                                               const Eigen::Vector2d& joint_goal,
                                               const ReferenceTrajectory& reference,
                                               double reference_time);

  RpytCommand HoverCommand() const;
  void Reset();
  // As MpcQuadrotorController's; k_t here is also the initial value of the state entry k_t.
  bool set_thrust_gain(double thrust_gain);
  bool set_attitude_bias(const Eigen::Vector2d& roll_pitch_bias);
  bool set_external_acceleration(const Eigen::Vector3d& acceleration);

  const MpcAerialManipulatorControllerConfig& config() const { return config_; }
  const MpcAerialManipulatorModel& model() const { return model_; }
  const MpcController& mpc() const { return mpc_; }

  static MpcControllerConfig MakeMpcConfig(const MpcAerialManipulatorControllerConfig& config);

 private:
  MpcAerialManipulatorParameters Parameters() const;
  Eigen::VectorXd HoverControl() const;

  MpcAerialManipulatorControllerConfig config_;
  double thrust_gain_;
  Eigen::Vector3d external_acceleration_ = Eigen::Vector3d::Zero();
  MpcAerialManipulatorModel model_;
  MpcController mpc_;
  Eigen::Vector2d attitude_bias_ = Eigen::Vector2d::Zero();
  bool has_set_point_ = false;
  Eigen::Vector3d commanded_euler_ = Eigen::Vector3d::Zero();  // ξ_c the autopilot holds
  Eigen::VectorXd state_;
};

}  // namespace sortie::controllers
