// Differential Dynamic Programming / Stagewise Newton for discrete optimal control problems
//
//   min_{u_0:N-1}  J = L_N(x_N) + sum_k L_k(x_k, u_k)          (2.5), (3.10)
//   s.t.           x_{k+1} = f(x_k, u_k),  u_min <= u_k <= u_max  (2.7), (3.11)
//
// The backward pass is Algorithm 2 (Riccati-like sweep of the second-order expansion (2.15) of the
// Bellman equation (2.14)), the forward pass with Armijo backtracking is Algorithm 3. With
// `use_second_order_dynamics` the backward pass adds the dynamics curvature V_x . f_xx (and f_ux,
// f_uu) to Q_xx, Q_ux, Q_uu, which turns DDP into the Stagewise Newton method of §3.3.4 [19].
//
// Control limits are handled inside the backward pass by a projected-Newton box QP on each stage
// (Tassa, Mansard and Todorov, "Control-limited differential dynamic programming", ICRA 2014):
// controls at an active bound get no feedback, and the forward pass clamps to the box.
//
// Every trajectory and workspace is sized at construction; Solve() never throws. Dimension
// mismatches between solver, dynamics and cost are programming errors and abort with a message.
#pragma once

#include <limits>
#include <string_view>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace sortie::controllers {

// Discrete dynamics x_{k+1} = f(x_k, u_k) (2.2) and its derivatives.
class DdpDynamics {
 public:
  virtual ~DdpDynamics() = default;

  virtual int StateDim() const = 0;
  virtual int ControlDim() const = 0;

  // next = f(x, u). `next` is already sized StateDim().
  virtual void Step(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                    Eigen::VectorXd* next) const = 0;

  // The linearisation dx_{k+1} = A dx_k + B du_k (3.16). `a` and `b` are already sized and may
  // hold stale values: implementations overwrite every entry.
  virtual void Linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::MatrixXd* a,
                         Eigen::MatrixXd* b) const = 0;

  // The second-order terms of Stagewise Newton: sum_i lambda_i * d^2 f_i, split into the blocks
  // f_xx (n x n), f_ux (m x n) and f_uu (m x m). The outputs are already sized; implementations
  // overwrite them. Returns false when the model does not provide them (the solver then falls back
  // to the Gauss-Newton / DDP-without-curvature backward pass).
  virtual bool SecondOrderTerms(const Eigen::VectorXd& /*x*/, const Eigen::VectorXd& /*u*/,
                                const Eigen::VectorXd& /*lambda*/, Eigen::MatrixXd* /*fxx*/,
                                Eigen::MatrixXd* /*fux*/, Eigen::MatrixXd* /*fuu*/) const {
    return false;
  }
};

// Stage costs L_k(x_k, u_k), k = 0..N-1, and terminal cost L_N(x_N) (2.5).
class DdpCost {
 public:
  virtual ~DdpCost() = default;

  virtual double StageCost(int k, const Eigen::VectorXd& x, const Eigen::VectorXd& u) const = 0;
  virtual double TerminalCost(const Eigen::VectorXd& x) const = 0;

  // Gradients and Hessians of L_k. Outputs are already sized; implementations overwrite them.
  virtual void StageDerivatives(int k, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                Eigen::VectorXd* lx, Eigen::VectorXd* lu, Eigen::MatrixXd* lxx,
                                Eigen::MatrixXd* luu, Eigen::MatrixXd* lux) const = 0;
  virtual void TerminalDerivatives(const Eigen::VectorXd& x, Eigen::VectorXd* lx,
                                   Eigen::MatrixXd* lxx) const = 0;
};

struct DdpConfig {
  // Iteration budget of one Solve() call (one control tick of the MPC).
  int max_iterations = 10;
  // Stagewise Newton: add the dynamics curvature to the backward pass (§3.3.4).
  bool use_second_order_dynamics = false;

  // Levenberg-Marquardt regularisation Q_uu + mu I with the quadratic schedule of Tassa et al.
  // (2012): mu grows by a factor that itself grows while backward passes or line searches fail,
  // and shrinks after successful iterations; below `regularization_min` it snaps to zero.
  double regularization_initial = 0.0;
  double regularization_min = 1e-6;
  double regularization_max = 1e10;
  double regularization_factor = 1.6;

  // Armijo line search of Algorithm 3: accept alpha when the actual cost decrease is at least
  // `armijo_fraction` times the decrease predicted by the quadratic model.
  double armijo_fraction = 1e-4;
  double line_search_shrink = 0.5;
  int max_line_search_steps = 12;

  // Convergence test, checked after every backward pass (so at most max_iterations times per
  // Solve) and after every accepted step. The solve has converged when either holds:
  //  (a) cost decrease: the decrease the quadratic model (2.15) predicts for a full step,
  //      -(dV_1 + dV_2), or the decrease an accepted step achieved, is below
  //      relative_tolerance * (1 + |J|);
  //  (b) gradient norm: the Newton step of every stage, k_k = -Q_uu^-1 Q_u on the free controls
  //      (Q_u is the gradient of J in u_k at the solution of the stage's QP), is below
  //      control_step_tolerance in every entry, in the controls' own units.
  // A solve that spends max_iterations without meeting either ends kBudgetSpent (its improved
  // plan is still used).
  double relative_tolerance = 1e-9;
  double control_step_tolerance = 1e-6;

  // Box on every control; empty vectors mean unbounded. Entries may be +-infinity.
  Eigen::VectorXd control_lower;
  Eigen::VectorXd control_upper;

  // A rollout whose cost exceeds this (or is not finite) is treated as diverged.
  double divergence_cost = 1e12;
};

enum class DdpStatus {
  kConverged,     // the convergence test of DdpConfig held (cost decrease or step norm)
  kBudgetSpent,   // max_iterations used without meeting the tolerance; the result improved
  kDiverged,      // the rollout blew up or no descent step was found at the largest mu
  kInvalidInput,  // non-finite initial state or warm start
};

std::string_view ToString(DdpStatus status);

struct DdpResult {
  DdpStatus status = DdpStatus::kInvalidInput;
  int iterations = 0;
  double cost = 0.0;
  // cost_history[0] is the cost of the warm start, then one entry per accepted iteration.
  std::vector<double> cost_history;
  double regularization = 0.0;
  // max_k |k_k|_inf of the last backward pass (test (b)); +infinity before the first.
  double step_norm = std::numeric_limits<double>::infinity();
};

class DdpSolver {
 public:
  // `horizon` is N, the number of control stages; states are x_0..x_N.
  DdpSolver(int state_dim, int control_dim, int horizon, DdpConfig config = {});

  int state_dim() const { return state_dim_; }
  int control_dim() const { return control_dim_; }
  int horizon() const { return horizon_; }
  const DdpConfig& config() const { return config_; }

  // Replaces the control trajectory (the warm start of the next Solve).
  void SetControls(const std::vector<Eigen::VectorXd>& controls);
  void FillControls(const Eigen::VectorXd& control);

  // Receding-horizon warm start: drops the first `steps` controls, moves the rest forward and
  // fills the tail with `fill` (Algorithm 1, "initialize controls from past iterations").
  void ShiftControls(int steps, const Eigen::VectorXd& fill);

  // Runs at most config().max_iterations DDP iterations from x0 with the stored controls as the
  // initial guess. On return states()/controls() hold the best trajectory found (never worse than
  // the warm start unless the warm start was already divergent).
  DdpResult Solve(const DdpDynamics& dynamics, const DdpCost& cost, const Eigen::VectorXd& x0);

  // The regularisation mu persists between Solve() calls (warm start of the schedule); this
  // returns it to config().regularization_initial.
  void ResetRegularization();
  double regularization() const { return mu_; }

  const std::vector<Eigen::VectorXd>& states() const { return states_; }
  const std::vector<Eigen::VectorXd>& controls() const { return controls_; }
  // Feedback gains K_k and feed-forward terms k_k of (2.16) from the last backward pass.
  const std::vector<Eigen::MatrixXd>& feedback_gains() const { return gains_; }
  const std::vector<Eigen::VectorXd>& feedforward() const { return feedforward_; }

 private:
  // Algorithm 3 for one step size; writes the candidate into new_states_/new_controls_ and
  // returns its cost (+infinity when the rollout is not finite).
  double ForwardPass(const DdpDynamics& dynamics, const DdpCost& cost, double alpha);
  // Algorithm 2 with regularisation mu. Returns false when some Q_uu is not positive definite.
  bool BackwardPass(const DdpDynamics& dynamics, const DdpCost& cost, double mu, bool second_order);
  // Projected-Newton box QP for min 0.5 du' H du + g' du, lower <= du <= upper. Fills du and the
  // mask of free controls; returns false when the free block of H is not positive definite.
  bool SolveBoxQp(const Eigen::MatrixXd& hessian, const Eigen::VectorXd& gradient,
                  const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, Eigen::VectorXd* du,
                  Eigen::Array<bool, Eigen::Dynamic, 1>* free);
  double Rollout(const DdpDynamics& dynamics, const DdpCost& cost);
  // Lists the non-zero entries of a stage's A into a_nonzeros_; true when they are few enough
  // for the sparse products of the backward pass.
  bool CollectNonZeros(const Eigen::MatrixXd& a);
  void IncreaseRegularization();
  void DecreaseRegularization();

  int state_dim_;
  int control_dim_;
  int horizon_;
  DdpConfig config_;
  bool has_limits_ = false;

  std::vector<Eigen::VectorXd> states_;
  std::vector<Eigen::VectorXd> controls_;
  std::vector<Eigen::VectorXd> new_states_;
  std::vector<Eigen::VectorXd> new_controls_;
  std::vector<Eigen::MatrixXd> gains_;
  std::vector<Eigen::VectorXd> feedforward_;
  std::vector<Eigen::MatrixXd> a_;
  std::vector<Eigen::MatrixXd> b_;

  // Predicted cost change of a step alpha: alpha * dv_linear_ + alpha^2 * dv_quadratic_.
  double dv_linear_ = 0.0;
  double dv_quadratic_ = 0.0;
  double step_norm_ = 0.0;  // max_k |k_k|_inf of the last backward pass
  double mu_ = 0.0;
  double mu_factor_ = 1.0;

  // Backward-pass workspace.
  Eigen::VectorXd vx_, qx_, qu_, lx_, lu_, lambda_;
  Eigen::MatrixXd vxx_, qxx_, quu_, qux_, lxx_, luu_, lux_, vxx_a_, vxx_b_;
  Eigen::MatrixXd fxx_, fux_, fuu_, quu_reg_, quu_k_;
  Eigen::VectorXd dx_, du_, du_lower_, du_upper_;
  Eigen::VectorXd box_gradient_, box_step_, box_candidate_, box_hx_;
  Eigen::Array<bool, Eigen::Dynamic, 1> free_;
  Eigen::MatrixXd free_hessian_, free_rhs_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  struct NonZero {
    int row;
    int col;
    double value;
  };
  std::vector<NonZero> a_nonzeros_;
  Eigen::MatrixXd vxx_a_t_;
};

}  // namespace sortie::controllers
