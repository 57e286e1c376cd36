// The discrete second-order closed-loop quadrotor model of (4.1) in the semi-implicit form of
// §4.1.3.1, as DDP dynamics for the MPC (§6.3.2). Frames, units and Euler convention as in
// types.h (ZYX, g = (0, 0, -9.81)).
//
// State (15): x = [p, ξ, v, ξ̇, ξ_c], with p, v in W, ξ = (roll, pitch, yaw), ξ̇ the Euler-angle
// rates and ξ_c the commanded Euler angles the autopilot tracks. The thesis writes the body rate ω
// in (4.1); its PD loop acts on Euler angles, so with ξ as the attitude coordinates the loop state
// is ξ̇ (as in (5.4)); ω = W(ξ) ξ̇ converts (types.h).
// Control (4): u = [u_t, ξ̇_c], the normalised thrust command (0-100) and the commanded Euler rates.
//
//   ξ_c'  = ξ_c + h ξ̇_c                                        (4.1), fifth row
//   ξ̈     = -k_p (ξ - ξ_c') - k_d (ξ̇ - c ξ̇_c) + α_e              (4.1), per axis
//   ξ̇'    = ξ̇ + h ξ̈,          ξ' = ξ + h/2 (ξ̇ + ξ̇')              §4.1.3.1 (semi-implicit)
//   v'    = v + h (g + a_e + k_t R(ξ) e_3 u_t),  p' = p + h/2 (v + v')
//
// The loop uses the commanded angle of the next step, ξ_c', as §4.1.3.1 does. c = 1 in (4.1);
// `command_rate_feedforward` sets c per axis to 0 for an autopilot that receives angle steps
// (roll and pitch of the RPYT interface) and only feeds the yaw rate forward.
//
// Jacobians and the second-order terms of Stagewise Newton are analytic: the only nonlinear term
// is k_t R(ξ) e_3 u_t.
#pragma once

#include <array>

#include <Eigen/Core>

#include "controllers/ddp_solver.h"
#include "controllers/types.h"

namespace sortie::controllers {

// z(ξ) = R(ξ) e_3, the body z axis in W, with its first and second derivatives in ξ.
struct ThrustDirection {
  Eigen::Vector3d value;
  Eigen::Matrix3d jacobian;                // (i, j) = ∂z_i/∂ξ_j
  std::array<Eigen::Matrix3d, 3> hessian;  // hessian[i](j, l) = ∂²z_i/∂ξ_j∂ξ_l
};
ThrustDirection EvaluateThrustDirection(const Eigen::Vector3d& euler);

struct MpcQuadrotorParameters {  // θ = [k_p, k_d, k_t, a_e, α_e] of (4.1)
  Eigen::Vector3d attitude_stiffness{150.0, 150.0, 4.0};    // k_p, 1/s^2
  Eigen::Vector3d attitude_damping{20.0, 20.0, 8.0};        // k_d, 1/s
  Eigen::Vector3d command_rate_feedforward{1.0, 1.0, 1.0};  // c, see above
  double thrust_gain = 0.2;                                 // k_t, (m/s^2) per normalised unit
  Eigen::Vector3d external_acceleration = Eigen::Vector3d::Zero();          // a_e, W, m/s^2
  Eigen::Vector3d external_angular_acceleration = Eigen::Vector3d::Zero();  // α_e, rad/s^2
};

class MpcQuadrotorModel : public DdpDynamics {
 public:
  static constexpr int kStateDim = 15;
  static constexpr int kControlDim = 4;
  // State layout.
  static constexpr int kPosition = 0;
  static constexpr int kEuler = 3;
  static constexpr int kVelocity = 6;
  static constexpr int kEulerRate = 9;
  static constexpr int kEulerCommand = 12;
  // Control layout.
  static constexpr int kThrust = 0;
  static constexpr int kEulerRateCommand = 1;

  // time_step h > 0 in s.
  MpcQuadrotorModel(MpcQuadrotorParameters parameters, double time_step);

  int StateDim() const override { return kStateDim; }
  int ControlDim() const override { return kControlDim; }
  void Step(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
            Eigen::VectorXd* next) const override;
  void Linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::MatrixXd* a,
                 Eigen::MatrixXd* b) const override;
  bool SecondOrderTerms(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                        const Eigen::VectorXd& lambda, Eigen::MatrixXd* fxx, Eigen::MatrixXd* fux,
                        Eigen::MatrixXd* fuu) const override;

  // The desired state and control at a reference point: position, velocity and yaw from the
  // reference, roll and pitch that produce its acceleration (the inversion (6.3)-(6.5)), hover-like
  // thrust ‖p̈_r - g‖ / k_t and the reference yaw rate as commanded yaw rate.
  void DesiredState(const ReferencePoint& reference, Eigen::VectorXd* state,
                    Eigen::VectorXd* control) const;

  const MpcQuadrotorParameters& parameters() const { return parameters_; }
  void set_parameters(const MpcQuadrotorParameters& parameters) { parameters_ = parameters; }
  double time_step() const { return time_step_; }

  // The 15-state block shared with the aerial-manipulator model (5.3)-(5.4): the same map with
  // the thrust gain given explicitly. `x` and `u` hold at least the quadrotor's entries.
  static void StepBlock(const MpcQuadrotorParameters& parameters, double thrust_gain, double h,
                        const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& u,
                        Eigen::Ref<Eigen::VectorXd> next);
  // Writes the 15 x 15 block of A and the 15 x 4 block of B; the partial derivatives of p', v'
  // with respect to k_t go to `thrust_gain_column` when not null.
  static void LinearizeBlock(const MpcQuadrotorParameters& parameters, double thrust_gain, double h,
                             const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& u,
                             Eigen::Ref<Eigen::MatrixXd> a, Eigen::Ref<Eigen::MatrixXd> b,
                             Eigen::Vector<double, kStateDim>* thrust_gain_column);

 private:
  MpcQuadrotorParameters parameters_;
  double time_step_;
};

// Roll and pitch that point the thrust along `thrust_acceleration` (= p̈ - g) at yaw ψ, the
// inversion (6.4)-(6.5).
Eigen::Vector2d RollPitchForAcceleration(const Eigen::Vector3d& thrust_acceleration, double yaw);

}  // namespace sortie::controllers
