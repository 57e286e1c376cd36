// The aerial manipulator feed-forward model of §5.2.2 ((5.2)-(5.8)) as DDP dynamics: the
// closed-loop quadrotor of mpc_quadrotor_model.h plus a 2-DOF arm whose servos track commanded
// joint angles as a second-order loop, and the thrust gain as a (constant) state.
//
// State (22), (5.2): x = [p, ξ, v, ξ̇, ξ_d, r, ṙ, r_d, k_t].
// Control (6), (5.1): u = [a_d, ξ̇_d, ṙ_d], normalised thrust, commanded Euler and joint rates.
//
//   a    = k_t a_d z̄(ξ) + g (+ a_e)                          (5.3), g = (0, 0, -9.81) here
//   ξ̈    = -k_pξ (ξ - ξ_d') - k_dξ (ξ̇ - c ξ̇_d)               (5.4), ξ_d' = ξ_d + h ξ̇_d
//   r̈    = -k_pr (r - r_d') - k_dr (ṙ - ṙ_d)                  (5.5), r_d' = r_d + h ṙ_d
//   ṙ'   = clamp(ṙ + h r̈, -ṙ_max, ṙ_max)                      (5.6)-(5.7), both signs
//   r'   = r + h/2 (ṙ' + ṙ),  k_t' = k_t                        (5.8)
//
// The quadrotor part is integrated exactly as in MpcQuadrotorModel (semi-implicit). The neural
// residual δτ of §5.2.2.3 is not modelled. The joint-rate clamp (5.7) is not differentiable at the
// bound; the Jacobian uses the one-sided derivative (zero for a clamped joint).
#pragma once

#include <Eigen/Core>

#include "controllers/ddp_solver.h"
#include "controllers/mpc_quadrotor_model.h"
#include "controllers/types.h"

namespace sortie::controllers {

struct MpcAerialManipulatorParameters {
  // k_pξ, k_dξ, c, a_e, α_e as for the quadrotor; its thrust_gain is only the nominal value used
  // by DesiredState (the model's k_t is the state entry).
  MpcQuadrotorParameters quadrotor;
  Eigen::Vector2d joint_stiffness{16.0, 16.0};  // k_pr, 1/s^2
  Eigen::Vector2d joint_damping{8.0, 8.0};      // k_dr, 1/s
  Eigen::Vector2d joint_rate_max{0.7, 0.7};     // ṙ_max of (5.7), rad/s (servo limit, §5.2.2)
};

class MpcAerialManipulatorModel : public DdpDynamics {
 public:
  static constexpr int kStateDim = 22;
  static constexpr int kControlDim = 6;
  // State layout; the first 15 entries are MpcQuadrotorModel's.
  static constexpr int kPosition = MpcQuadrotorModel::kPosition;
  static constexpr int kEuler = MpcQuadrotorModel::kEuler;
  static constexpr int kVelocity = MpcQuadrotorModel::kVelocity;
  static constexpr int kEulerRate = MpcQuadrotorModel::kEulerRate;
  static constexpr int kEulerCommand = MpcQuadrotorModel::kEulerCommand;
  static constexpr int kJoint = 15;
  static constexpr int kJointRate = 17;
  static constexpr int kJointCommand = 19;
  static constexpr int kThrustGain = 21;
  // Control layout.
  static constexpr int kThrust = MpcQuadrotorModel::kThrust;
  static constexpr int kEulerRateCommand = MpcQuadrotorModel::kEulerRateCommand;
  static constexpr int kJointRateCommand = 4;

  // time_step h > 0 in s.
  MpcAerialManipulatorModel(MpcAerialManipulatorParameters parameters, double time_step);

  int StateDim() const override { return kStateDim; }
  int ControlDim() const override { return kControlDim; }
  void Step(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
            Eigen::VectorXd* next) const override;
  void Linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::MatrixXd* a,
                 Eigen::MatrixXd* b) const override;
  bool SecondOrderTerms(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                        const Eigen::VectorXd& lambda, Eigen::MatrixXd* fxx, Eigen::MatrixXd* fux,
                        Eigen::MatrixXd* fuu) const override;

  // Desired state and control: the quadrotor's (MpcQuadrotorModel::DesiredState with the nominal
  // thrust gain, or `thrust_gain` when positive), the arm at rest at `joint_angles`, and k_t.
  void DesiredState(const ReferencePoint& reference, const Eigen::Vector2d& joint_angles,
                    double thrust_gain, Eigen::VectorXd* state, Eigen::VectorXd* control) const;

  const MpcAerialManipulatorParameters& parameters() const { return parameters_; }
  void set_parameters(const MpcAerialManipulatorParameters& parameters) {
    parameters_ = parameters;
  }
  double time_step() const { return time_step_; }

 private:
  MpcAerialManipulatorParameters parameters_;
  double time_step_;
};

}  // namespace sortie::controllers
