#include "controllers/ddp_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "base/check.h"

namespace sortie::controllers {
namespace {

// A broken invariant (dimension mismatch between solver, model and cost): abort with a message.
constexpr double kInfinity = std::numeric_limits<double>::infinity();

}  // namespace

std::string_view ToString(DdpStatus status) {
  switch (status) {
    case DdpStatus::kConverged:
      return "converged";
    case DdpStatus::kBudgetSpent:
      return "budget spent";
    case DdpStatus::kDiverged:
      return "diverged";
    case DdpStatus::kInvalidInput:
      return "invalid input";
  }
  return "unknown";
}

DdpSolver::DdpSolver(int state_dim, int control_dim, int horizon, DdpConfig config)
    : state_dim_(state_dim), control_dim_(control_dim), horizon_(horizon), config_(config) {
  SORTIE_CHECK(state_dim > 0 && control_dim > 0 && horizon > 0, "dimensions must be positive");
  SORTIE_CHECK(config_.max_iterations >= 0, "max_iterations must be non-negative");
  const int n = state_dim;
  const int m = control_dim;
  if (config_.control_lower.size() == 0)
    config_.control_lower = Eigen::VectorXd::Constant(m, -kInfinity);
  if (config_.control_upper.size() == 0)
    config_.control_upper = Eigen::VectorXd::Constant(m, kInfinity);
  SORTIE_CHECK(config_.control_lower.size() == m && config_.control_upper.size() == m,
               "control limits must have control_dim entries");
  SORTIE_CHECK((config_.control_lower.array() <= config_.control_upper.array()).all(),
               "control_lower must not exceed control_upper");
  has_limits_ = config_.control_lower.array().isFinite().any() ||
                config_.control_upper.array().isFinite().any();

  states_.assign(horizon + 1, Eigen::VectorXd::Zero(n));
  new_states_ = states_;
  controls_.assign(horizon, Eigen::VectorXd::Zero(m));
  new_controls_ = controls_;
  gains_.assign(horizon, Eigen::MatrixXd::Zero(m, n));
  feedforward_.assign(horizon, Eigen::VectorXd::Zero(m));
  a_.assign(horizon, Eigen::MatrixXd::Zero(n, n));
  b_.assign(horizon, Eigen::MatrixXd::Zero(n, m));

  vx_.setZero(n);
  qx_.setZero(n);
  lx_.setZero(n);
  lambda_.setZero(n);
  qu_.setZero(m);
  lu_.setZero(m);
  vxx_.setZero(n, n);
  qxx_.setZero(n, n);
  lxx_.setZero(n, n);
  vxx_a_.setZero(n, n);
  fxx_.setZero(n, n);
  vxx_b_.setZero(n, m);
  quu_.setZero(m, m);
  luu_.setZero(m, m);
  fuu_.setZero(m, m);
  quu_reg_.setZero(m, m);
  qux_.setZero(m, n);
  lux_.setZero(m, n);
  fux_.setZero(m, n);
  quu_k_.setZero(m, n);
  dx_.setZero(n);
  du_.setZero(m);
  du_lower_.setZero(m);
  du_upper_.setZero(m);
  box_gradient_.setZero(m);
  box_step_.setZero(m);
  box_candidate_.setZero(m);
  box_hx_.setZero(m);
  free_.setConstant(m, true);
  free_hessian_.setZero(m, m);
  free_rhs_.setZero(m, n);
  // Sizes the factorisation's storage up front (no allocation in Solve). Not by assigning
  // LLT(m): that constructor leaves the status member uninitialised, and copying it is undefined
  // behaviour (UBSan's invalid-enum-load aborted every `--controller mpc` trial).
  llt_.compute(Eigen::MatrixXd::Identity(m, m));
  vxx_a_t_.setZero(n, n);
  a_nonzeros_.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  mu_ = config_.regularization_initial;
}

void DdpSolver::ResetRegularization() {
  mu_ = config_.regularization_initial;
  mu_factor_ = 1.0;
}

void DdpSolver::SetControls(const std::vector<Eigen::VectorXd>& controls) {
  SORTIE_CHECK(static_cast<int>(controls.size()) == horizon_, "SetControls needs horizon entries");
  for (int k = 0; k < horizon_; ++k) {
    SORTIE_CHECK(controls[k].size() == control_dim_, "SetControls: wrong control size");
    controls_[k] = controls[k];
  }
}

void DdpSolver::FillControls(const Eigen::VectorXd& control) {
  SORTIE_CHECK(control.size() == control_dim_, "FillControls: wrong control size");
  for (Eigen::VectorXd& u : controls_) u = control;
}

void DdpSolver::ShiftControls(int steps, const Eigen::VectorXd& fill) {
  SORTIE_CHECK(fill.size() == control_dim_, "ShiftControls: wrong fill size");
  steps = std::max(steps, 0);
  for (int k = 0; k < horizon_; ++k) {
    if (k + steps < horizon_) {
      controls_[k].swap(controls_[k + steps]);
    } else {
      controls_[k] = fill;
    }
  }
}

double DdpSolver::Rollout(const DdpDynamics& dynamics, const DdpCost& cost) {
  double total = 0.0;
  for (int k = 0; k < horizon_; ++k) {
    controls_[k] = controls_[k].cwiseMax(config_.control_lower).cwiseMin(config_.control_upper);
    total += cost.StageCost(k, states_[k], controls_[k]);
    dynamics.Step(states_[k], controls_[k], &states_[k + 1]);
    if (!states_[k + 1].allFinite()) return kInfinity;
  }
  total += cost.TerminalCost(states_[horizon_]);
  return std::isfinite(total) ? total : kInfinity;
}

// Algorithm 3 (one pass for a given alpha): u'_k = u_k + alpha k_k + K_k (x'_k - x_k).
double DdpSolver::ForwardPass(const DdpDynamics& dynamics, const DdpCost& cost, double alpha) {
  new_states_[0] = states_[0];
  double total = 0.0;
  for (int k = 0; k < horizon_; ++k) {
    dx_ = new_states_[k] - states_[k];
    du_.noalias() = gains_[k] * dx_;
    new_controls_[k] = (controls_[k] + alpha * feedforward_[k] + du_)
                           .cwiseMax(config_.control_lower)
                           .cwiseMin(config_.control_upper);
    total += cost.StageCost(k, new_states_[k], new_controls_[k]);
    dynamics.Step(new_states_[k], new_controls_[k], &new_states_[k + 1]);
    if (!new_states_[k + 1].allFinite()) return kInfinity;
  }
  total += cost.TerminalCost(new_states_[horizon_]);
  return std::isfinite(total) ? total : kInfinity;
}

bool DdpSolver::SolveBoxQp(const Eigen::MatrixXd& hessian, const Eigen::VectorXd& gradient,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                           Eigen::VectorXd* du, Eigen::Array<bool, Eigen::Dynamic, 1>* free) {
  const int m = control_dim_;
  constexpr int kMaxIterations = 50;
  constexpr double kGradientTolerance = 1e-12;
  Eigen::VectorXd& x = *du;
  x = x.cwiseMax(lower).cwiseMin(upper);

  // The free block is solved inside a full m x m system whose clamped rows and columns are
  // replaced by the identity, so the factorisation never changes size.
  auto factor_free_block = [&]() {
    box_gradient_.noalias() = hessian * x;
    box_gradient_ += gradient;
    for (int i = 0; i < m; ++i) {
      const bool clamped = (x(i) <= lower(i) && box_gradient_(i) > 0.0) ||
                           (x(i) >= upper(i) && box_gradient_(i) < 0.0);
      (*free)(i) = !clamped;
    }
    free_hessian_ = hessian;
    for (int i = 0; i < m; ++i) {
      if ((*free)(i)) continue;
      free_hessian_.row(i).setZero();
      free_hessian_.col(i).setZero();
      free_hessian_(i, i) = 1.0;
    }
    llt_.compute(free_hessian_);
    return llt_.info() == Eigen::Success;
  };

  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    if (!factor_free_block()) return false;
    if (!free->any()) break;
    for (int i = 0; i < m; ++i) box_step_(i) = (*free)(i) ? box_gradient_(i) : 0.0;
    if (box_step_.norm() < kGradientTolerance) break;
    llt_.solveInPlace(box_step_);
    box_step_ = -box_step_;

    // Projected Armijo backtracking on the quadratic 0.5 du'H du + g'du.
    const auto quadratic = [&](const Eigen::VectorXd& v) {
      box_hx_.noalias() = hessian * v;
      return 0.5 * v.dot(box_hx_) + gradient.dot(v);
    };
    const double value = quadratic(x);
    double step = 1.0;
    bool accepted = false;
    double candidate_value = value;
    while (step > 1e-10) {
      box_candidate_ = (x + step * box_step_).cwiseMax(lower).cwiseMin(upper);
      candidate_value = quadratic(box_candidate_);
      if (candidate_value - value <= 0.1 * box_gradient_.dot(box_candidate_ - x)) {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) break;
    x = box_candidate_;
    if (value - candidate_value < 1e-14 * (1.0 + std::abs(value))) break;
  }
  // Final active set and factorisation for the feedback gains.
  return factor_free_block();
}

// Algorithm 2, in the form of Tassa et al. (2012) that stays consistent when Q_uu is regularised
// or some controls are clamped:
//   V_x  = Q_x + K' Q_uu k + K' Q_u + Q_ux' k,
//   V_xx = Q_xx + K' Q_uu K + K' Q_ux + Q_ux' K.
// Without regularisation and limits these reduce to the thesis's V_x = Q_x + K' Q_u and
// V_xx = Q_xx + K' Q_ux.
bool DdpSolver::BackwardPass(const DdpDynamics& dynamics, const DdpCost& cost, double mu,
                             bool second_order) {
  const int m = control_dim_;
  cost.TerminalDerivatives(states_[horizon_], &vx_, &vxx_);
  dv_linear_ = 0.0;
  dv_quadratic_ = 0.0;
  step_norm_ = 0.0;
  for (int k = horizon_ - 1; k >= 0; --k) {
    const Eigen::MatrixXd& a = a_[k];
    const Eigen::MatrixXd& b = b_[k];
    cost.StageDerivatives(k, states_[k], controls_[k], &lx_, &lu_, &lxx_, &luu_, &lux_);

    qx_ = lx_;
    qx_.noalias() += a.transpose() * vx_;
    qu_ = lu_;
    qu_.noalias() += b.transpose() * vx_;
    qxx_ = lxx_;
    if (CollectNonZeros(a)) {
      // A is mostly zero for the shipped models (identity plus a few coupling blocks): form
      // V_xx A and A' (V_xx A) from its non-zeros, about a fifth of the dense products' work.
      vxx_a_.setZero();
      for (const NonZero& e : a_nonzeros_) vxx_a_.col(e.col) += e.value * vxx_.col(e.row);
      // A' (V_xx A) = (V_xx A)' A (V_xx is symmetric): column updates from (V_xx A)'.
      vxx_a_t_ = vxx_a_.transpose();
      for (const NonZero& e : a_nonzeros_) qxx_.col(e.col) += e.value * vxx_a_t_.col(e.row);
    } else {
      vxx_a_.noalias() = vxx_ * a;
      qxx_.noalias() += a.transpose() * vxx_a_;
    }
    // The products with an m-wide factor are skinny (m = 4-6): coefficient-based evaluation
    // avoids the blocked GEMM's packing, which dominates at these sizes.
    vxx_b_.noalias() = vxx_.lazyProduct(b);
    quu_ = luu_;
    quu_.noalias() += b.transpose().lazyProduct(vxx_b_);
    qux_ = lux_;
    qux_.noalias() += b.transpose().lazyProduct(vxx_a_);

    // Stagewise Newton: the curvature of the dynamics weighted by V_x of the next stage.
    if (second_order &&
        dynamics.SecondOrderTerms(states_[k], controls_[k], vx_, &fxx_, &fux_, &fuu_)) {
      qxx_ += fxx_;
      qux_ += fux_;
      quu_ += fuu_;
    }

    quu_reg_ = quu_;
    quu_reg_.diagonal().array() += mu;

    Eigen::VectorXd& k_ff = feedforward_[k];
    Eigen::MatrixXd& k_fb = gains_[k];
    if (has_limits_) {
      du_lower_ = config_.control_lower - controls_[k];
      du_upper_ = config_.control_upper - controls_[k];
      if (!k_ff.allFinite()) k_ff.setZero();
      if (!SolveBoxQp(quu_reg_, qu_, du_lower_, du_upper_, &k_ff, &free_)) return false;
      free_rhs_ = qux_;
      for (int i = 0; i < m; ++i) {
        if (!free_(i)) free_rhs_.row(i).setZero();
      }
      llt_.solveInPlace(free_rhs_);
      k_fb = -free_rhs_;
    } else {
      llt_.compute(quu_reg_);
      if (llt_.info() != Eigen::Success) return false;
      k_ff = qu_;
      llt_.solveInPlace(k_ff);
      k_ff = -k_ff;
      k_fb = qux_;
      llt_.solveInPlace(k_fb);
      k_fb = -k_fb;
    }

    step_norm_ = std::max(step_norm_, k_ff.cwiseAbs().maxCoeff());
    // Expected change of the cost for a step alpha: alpha k'Q_u + alpha^2/2 k'Q_uu k.
    du_.noalias() = quu_ * k_ff;
    dv_linear_ += k_ff.dot(qu_);
    dv_quadratic_ += 0.5 * k_ff.dot(du_);
    du_ += qu_;
    vx_ = qx_;
    vx_.noalias() += k_fb.transpose() * du_;
    vx_.noalias() += qux_.transpose() * k_ff;

    quu_k_.noalias() = quu_.lazyProduct(k_fb);
    quu_k_ += qux_;
    vxx_ = qxx_;
    vxx_.noalias() += k_fb.transpose().lazyProduct(quu_k_);
    vxx_.noalias() += qux_.transpose().lazyProduct(k_fb);
    // Symmetrise in place: V_xx = (V_xx + V_xx') / 2 without an aliasing temporary.
    for (int i = 0; i < state_dim_; ++i) {
      for (int j = i + 1; j < state_dim_; ++j) {
        const double mean = 0.5 * (vxx_(i, j) + vxx_(j, i));
        vxx_(i, j) = mean;
        vxx_(j, i) = mean;
      }
    }
    if (!vx_.allFinite() || !vxx_.allFinite()) return false;
  }
  return true;
}

bool DdpSolver::CollectNonZeros(const Eigen::MatrixXd& a) {
  a_nonzeros_.clear();
  const int n = state_dim_;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (a(i, j) != 0.0) a_nonzeros_.push_back({i, j, a(i, j)});
    }
  }
  // Worth it below about a third of the entries (each non-zero costs two column updates).
  return 3 * a_nonzeros_.size() < static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
}

void DdpSolver::IncreaseRegularization() {
  mu_factor_ = std::max(config_.regularization_factor, mu_factor_ * config_.regularization_factor);
  mu_ = std::max(config_.regularization_min, mu_ * mu_factor_);
}

void DdpSolver::DecreaseRegularization() {
  mu_factor_ =
      std::min(1.0 / config_.regularization_factor, mu_factor_ / config_.regularization_factor);
  mu_ *= mu_factor_;
  if (mu_ < config_.regularization_min) mu_ = 0.0;
}

DdpResult DdpSolver::Solve(const DdpDynamics& dynamics, const DdpCost& cost,
                           const Eigen::VectorXd& x0) {
  SORTIE_CHECK(dynamics.StateDim() == state_dim_ && dynamics.ControlDim() == control_dim_,
               "dynamics dimensions differ from the solver's");
  SORTIE_CHECK(x0.size() == state_dim_, "x0 has the wrong size");
  DdpResult result;
  result.cost_history.reserve(config_.max_iterations + 1);
  // mu carries over from the previous Solve: consecutive MPC ticks solve nearly the same
  // problem, and re-growing mu from zero would cost a backward pass per failed factorisation.
  mu_factor_ = 1.0;
  result.regularization = mu_;

  bool controls_finite = true;
  for (const Eigen::VectorXd& u : controls_) controls_finite = controls_finite && u.allFinite();
  if (!x0.allFinite() || !controls_finite) {
    result.status = DdpStatus::kInvalidInput;
    result.cost = kInfinity;
    return result;
  }

  states_[0] = x0;
  double current_cost = Rollout(dynamics, cost);
  result.cost = current_cost;
  if (!std::isfinite(current_cost) || current_cost > config_.divergence_cost) {
    result.status = DdpStatus::kDiverged;
    return result;
  }
  result.cost_history.push_back(current_cost);

  const bool second_order = config_.use_second_order_dynamics;
  result.status = DdpStatus::kBudgetSpent;
  while (result.iterations < config_.max_iterations) {
    for (int k = 0; k < horizon_; ++k) dynamics.Linearize(states_[k], controls_[k], &a_[k], &b_[k]);

    bool backward_ok = false;
    while (mu_ <= config_.regularization_max) {
      if (BackwardPass(dynamics, cost, mu_, second_order)) {
        backward_ok = true;
        break;
      }
      IncreaseRegularization();
    }
    if (!backward_ok) {
      result.status = DdpStatus::kDiverged;
      break;
    }

    // The convergence test of DdpConfig: (a) predicted decrease, (b) Newton step norm.
    const double tolerance = config_.relative_tolerance * (1.0 + std::abs(current_cost));
    const double predicted_full_step = -(dv_linear_ + dv_quadratic_);
    result.step_norm = step_norm_;
    if (predicted_full_step < tolerance || step_norm_ <= config_.control_step_tolerance) {
      result.status = DdpStatus::kConverged;
      break;
    }

    // Algorithm 3: backtrack alpha until the Armijo condition holds.
    double alpha = 1.0;
    double new_cost = kInfinity;
    bool accepted = false;
    for (int step = 0; step < config_.max_line_search_steps; ++step) {
      new_cost = ForwardPass(dynamics, cost, alpha);
      const double predicted = -(alpha * dv_linear_ + alpha * alpha * dv_quadratic_);
      const double actual = current_cost - new_cost;
      if (std::isfinite(new_cost) && actual > 0.0 &&
          actual >= config_.armijo_fraction * predicted) {
        accepted = true;
        break;
      }
      alpha *= config_.line_search_shrink;
    }
    ++result.iterations;

    if (!accepted) {
      IncreaseRegularization();
      if (mu_ > config_.regularization_max) {
        result.status = DdpStatus::kDiverged;
        break;
      }
      continue;
    }
    states_.swap(new_states_);
    controls_.swap(new_controls_);
    const double improvement = current_cost - new_cost;
    current_cost = new_cost;
    result.cost_history.push_back(current_cost);
    DecreaseRegularization();
    if (improvement < tolerance) {
      result.status = DdpStatus::kConverged;
      break;
    }
  }
  result.cost = current_cost;
  result.regularization = mu_;
  return result;
}

}  // namespace sortie::controllers
