#include "controllers/mpc_tracking_cost.h"

#include <cstdio>
#include <cstdlib>

#include "base/check.h"
#include "controllers/types.h"

namespace sortie::controllers {
MpcTrackingCost::MpcTrackingCost(int state_dim, int control_dim, int horizon,
                                 MpcTrackingWeights weights, std::vector<int> angle_indices)
    : state_dim_(state_dim),
      control_dim_(control_dim),
      horizon_(horizon),
      angle_indices_(std::move(angle_indices)),
      desired_states_(horizon + 1, Eigen::VectorXd::Zero(state_dim)),
      desired_controls_(horizon + 1, Eigen::VectorXd::Zero(control_dim)),
      error_(Eigen::VectorXd::Zero(state_dim)),
      control_error_(Eigen::VectorXd::Zero(control_dim)) {
  SORTIE_CHECK(state_dim > 0 && control_dim > 0 && horizon > 0, "dimensions must be positive");
  for (int index : angle_indices_) {
    SORTIE_CHECK(index >= 0 && index < state_dim, "angle index out of range");
  }
  set_weights(weights);
}

void MpcTrackingCost::set_weights(const MpcTrackingWeights& weights) {
  SORTIE_CHECK(weights.state.size() == state_dim_ && weights.terminal.size() == state_dim_ &&
                   weights.control.size() == control_dim_,
               "weight sizes differ from the dimensions");
  SORTIE_CHECK((weights.state.array() >= 0.0).all() && (weights.terminal.array() >= 0.0).all() &&
                   (weights.control.array() > 0.0).all(),
               "weights must be Q >= 0, Qf >= 0, R > 0");
  weights_ = weights;
}

void MpcTrackingCost::SetStageReference(int k, const Eigen::VectorXd& state,
                                        const Eigen::VectorXd& control) {
  SORTIE_CHECK(k >= 0 && k < horizon_, "stage out of range");
  SORTIE_CHECK(state.size() == state_dim_ && control.size() == control_dim_, "wrong sizes");
  desired_states_[k] = state;
  desired_controls_[k] = control;
}

void MpcTrackingCost::SetTerminalReference(const Eigen::VectorXd& state) {
  SORTIE_CHECK(state.size() == state_dim_, "wrong size");
  desired_states_[horizon_] = state;
}

bool MpcTrackingCost::SampleReference(const MpcStageReference& reference, double start_time,
                                      double time_step) {
  bool finite = true;
  for (int k = 0; k <= horizon_; ++k) {
    reference(start_time + k * time_step, &desired_states_[k], &desired_controls_[k]);
    finite = finite && desired_states_[k].allFinite() && desired_controls_[k].allFinite();
  }
  return finite;
}

const Eigen::VectorXd& MpcTrackingCost::StateError(const Eigen::VectorXd& x,
                                                   const Eigen::VectorXd& desired) const {
  error_ = x - desired;
  for (int index : angle_indices_) error_(index) = WrapAngle(error_(index));
  return error_;
}

double MpcTrackingCost::StageCost(int k, const Eigen::VectorXd& x, const Eigen::VectorXd& u) const {
  const Eigen::VectorXd& e = StateError(x, desired_states_[k]);
  control_error_ = u - desired_controls_[k];
  return 0.5 * (e.array().square() * weights_.state.array()).sum() +
         0.5 * (control_error_.array().square() * weights_.control.array()).sum();  // (3.12)
}

double MpcTrackingCost::TerminalCost(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd& e = StateError(x, desired_states_[horizon_]);
  return 0.5 * (e.array().square() * weights_.terminal.array()).sum();  // (3.13)
}

void MpcTrackingCost::StageDerivatives(int k, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                       Eigen::VectorXd* lx, Eigen::VectorXd* lu,
                                       Eigen::MatrixXd* lxx, Eigen::MatrixXd* luu,
                                       Eigen::MatrixXd* lux) const {
  const Eigen::VectorXd& e = StateError(x, desired_states_[k]);
  *lx = weights_.state.cwiseProduct(e);
  *lu = weights_.control.cwiseProduct(u - desired_controls_[k]);
  lxx->setZero();
  lxx->diagonal() = weights_.state;
  luu->setZero();
  luu->diagonal() = weights_.control;
  lux->setZero();
}

void MpcTrackingCost::TerminalDerivatives(const Eigen::VectorXd& x, Eigen::VectorXd* lx,
                                          Eigen::MatrixXd* lxx) const {
  const Eigen::VectorXd& e = StateError(x, desired_states_[horizon_]);
  *lx = weights_.terminal.cwiseProduct(e);
  lxx->setZero();
  lxx->diagonal() = weights_.terminal;
}

}  // namespace sortie::controllers
