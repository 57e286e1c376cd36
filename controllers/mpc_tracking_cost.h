// Quadratic tracking cost for the MPC (§3.3.1, §6.3.2):
//
//   L_k(x_k, u_k) = 1/2 ‖x_k - x_d,k‖²_Q + 1/2 ‖u_k - u_d,k‖²_R,  k = 0..N-1      (3.12)
//   L_N(x_N)      = 1/2 ‖x_N - x_d,N‖²_Qf                                         (3.13)
//
// with diagonal Q ≥ 0, R > 0, Q_f ≥ 0 and a time-varying desired trajectory (x_d,k, u_d,k) that a
// model builds from a reference (MpcQuadrotorModel::DesiredState and the aerial manipulator's).
// Entries listed as angles (yaw) enter the error wrapped to (-π, π], so a reference that winds up
// its yaw is tracked the short way round; the wrap has unit derivative almost everywhere.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "controllers/ddp_solver.h"

namespace sortie::controllers {

struct MpcTrackingWeights {
  Eigen::VectorXd state;     // diagonal of Q, state_dim entries ≥ 0
  Eigen::VectorXd control;   // diagonal of R, control_dim entries > 0
  Eigen::VectorXd terminal;  // diagonal of Q_f, state_dim entries ≥ 0
};

// Fills the desired state and control at time t (s). `state` and `control` are pre-sized.
using MpcStageReference =
    std::function<void(double t, Eigen::VectorXd* state, Eigen::VectorXd* control)>;

class MpcTrackingCost : public DdpCost {
 public:
  // Wrong weight sizes or negative weights are programming errors (abort with a message).
  MpcTrackingCost(int state_dim, int control_dim, int horizon, MpcTrackingWeights weights,
                  std::vector<int> angle_indices = {});

  // Sampled reference: stage k in 0..N-1, and the terminal state.
  void SetStageReference(int k, const Eigen::VectorXd& state, const Eigen::VectorXd& control);
  void SetTerminalReference(const Eigen::VectorXd& state);
  // Reference as a function of time: stage k gets reference(start_time + k * time_step), k = 0..N
  // (the control of stage N is unused). Returns false if any sample is not finite; the cost then
  // keeps whatever was sampled and must not be used.
  bool SampleReference(const MpcStageReference& reference, double start_time, double time_step);

  double StageCost(int k, const Eigen::VectorXd& x, const Eigen::VectorXd& u) const override;
  double TerminalCost(const Eigen::VectorXd& x) const override;
  void StageDerivatives(int k, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                        Eigen::VectorXd* lx, Eigen::VectorXd* lu, Eigen::MatrixXd* lxx,
                        Eigen::MatrixXd* luu, Eigen::MatrixXd* lux) const override;
  void TerminalDerivatives(const Eigen::VectorXd& x, Eigen::VectorXd* lx,
                           Eigen::MatrixXd* lxx) const override;

  const MpcTrackingWeights& weights() const { return weights_; }
  void set_weights(const MpcTrackingWeights& weights);
  const std::vector<Eigen::VectorXd>& desired_states() const { return desired_states_; }
  const std::vector<Eigen::VectorXd>& desired_controls() const { return desired_controls_; }

 private:
  // x - x_d with the angle entries wrapped, into error_ (mutable workspace).
  const Eigen::VectorXd& StateError(const Eigen::VectorXd& x, const Eigen::VectorXd& desired) const;

  int state_dim_;
  int control_dim_;
  int horizon_;
  MpcTrackingWeights weights_;
  std::vector<int> angle_indices_;
  std::vector<Eigen::VectorXd> desired_states_;    // N + 1
  std::vector<Eigen::VectorXd> desired_controls_;  // N + 1 (the last only as sampling scratch)
  mutable Eigen::VectorXd error_;
  mutable Eigen::VectorXd control_error_;
};

}  // namespace sortie::controllers
