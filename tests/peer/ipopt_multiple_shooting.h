// A peer for the DDP MPC (issue 10): the same discrete optimal control problem as DdpSolver
//
//   min   J = L_N(x_N) + sum_k L_k(x_k, u_k)                          (2.5), (3.10)
//   s.t.  x_0 = x_init,  x_{k+1} - f(x_k, u_k) = 0,  u_min <= u_k <= u_max   (2.7), (3.11)
//
// transcribed as direct multiple shooting and solved by Ipopt (interior point, MUMPS). The decision
// vector is z = (x_0..x_N, u_0..u_{N-1}); the constraint Jacobian has the blocks I, -A_k, -B_k of
// DdpDynamics::Linearize; the Lagrangian Hessian is block-diagonal per stage: the cost Hessians of
// DdpCost plus the dynamics curvature sum_i mu_i d^2 f_i from DdpDynamics::SecondOrderTerms with
// mu = -lambda_{k+1} (the multipliers of x_{k+1} - f = 0). A model without SecondOrderTerms gets
// Ipopt's limited-memory quasi-Newton Hessian instead.
//
// The sparsity of A, B and the stage Hessians is not part of the DdpDynamics/DdpCost contract, so
// it is probed: the union of the non-zeros at every warm-start stage and at seeded random
// perturbations of it (plus the diagonals). Entries that later turn out non-zero outside the
// probed pattern are dropped and their largest magnitude is reported (`dropped_derivative`), so a
// caller can tell; `probe_sparsity = false` uses dense blocks.
//
// Test and benchmark code only: Ipopt is not a dependency of any sortie library.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "controllers/ddp_solver.h"

namespace sortie::peer {

struct IpoptMultipleShootingOptions {
  int max_iterations = 3000;
  double tolerance = 1e-8;  // Ipopt's `tol` (scaled NLP error)
  // false, or a model whose SecondOrderTerms returns false: limited-memory quasi-Newton.
  bool exact_hessian = true;
  std::string mu_strategy = "monotone";  // Ipopt's `mu_strategy`: "monotone" or "adaptive"
  // Early stop (regular iterations only): as soon as the objective is <= stop_objective and the
  // unscaled constraint violation (max norm) is <= stop_violation. The default never stops.
  double stop_objective = -std::numeric_limits<double>::infinity();
  double stop_violation = 1e-6;
  bool probe_sparsity = true;
  // Ipopt's console output (0: none; 5: per-iteration log and timing statistics) for diagnosis.
  int print_level = 0;
};

struct IpoptMultipleShootingResult {
  int ipopt_status = 0;    // Ipopt::ApplicationReturnStatus (0 = Solve_Succeeded, 5 = user stop)
  bool succeeded = false;  // converged to tolerance, or stopped early at the target
  bool stopped_at_target = false;  // the early stop fired
  int iterations = 0;
  double cost = std::numeric_limits<double>::infinity();                  // J at the returned z
  double constraint_violation = std::numeric_limits<double>::infinity();  // max |g(z)|
  // max_k |x_{k+1} - f(x_k, u_k)| re-evaluated on the returned z, without the x_0 row.
  double dynamics_violation = std::numeric_limits<double>::infinity();
  bool exact_hessian = false;       // whether the exact Lagrangian Hessian was used
  double dropped_derivative = 0.0;  // largest derivative entry outside the probed pattern
  int jacobian_nonzeros = 0;
  int hessian_nonzeros = 0;
  std::vector<Eigen::VectorXd> states;    // x_0..x_N
  std::vector<Eigen::VectorXd> controls;  // u_0..u_{N-1}
};

// Ipopt with the options above, created and initialised once (Ipopt registers and reads its
// options then), so repeated solves - an MPC loop, a benchmark - pay only for the solve.
class IpoptMultipleShootingSolver {
 public:
  explicit IpoptMultipleShootingSolver(IpoptMultipleShootingOptions options = {});
  ~IpoptMultipleShootingSolver();
  IpoptMultipleShootingSolver(const IpoptMultipleShootingSolver&) = delete;
  IpoptMultipleShootingSolver& operator=(const IpoptMultipleShootingSolver&) = delete;

  // Changes apply from the next Solve(), except print_level (read at construction).
  IpoptMultipleShootingOptions& options() { return options_; }

  // Solves the problem from the warm start `controls` (N entries, clamped to the box and rolled
  // out from x_init for the initial states). `control_lower`/`control_upper` are as in DdpConfig
  // (empty: unbounded; entries may be infinite). Deterministic; prints nothing. Dimension
  // mismatches abort.
  IpoptMultipleShootingResult Solve(const controllers::DdpDynamics& dynamics,
                                    const controllers::DdpCost& cost,
                                    const Eigen::VectorXd& control_lower,
                                    const Eigen::VectorXd& control_upper,
                                    const Eigen::VectorXd& x_init,
                                    const std::vector<Eigen::VectorXd>& controls);

 private:
  struct Application;
  IpoptMultipleShootingOptions options_;
  std::unique_ptr<Application> application_;
};

// One solve with a fresh IpoptMultipleShootingSolver.
IpoptMultipleShootingResult SolveMultipleShooting(const controllers::DdpDynamics& dynamics,
                                                  const controllers::DdpCost& cost,
                                                  const Eigen::VectorXd& control_lower,
                                                  const Eigen::VectorXd& control_upper,
                                                  const Eigen::VectorXd& x_init,
                                                  const std::vector<Eigen::VectorXd>& controls,
                                                  const IpoptMultipleShootingOptions& options = {});

// Ipopt's finite-difference derivative checker (`derivative_test second-order`, or first-order
// for a model without SecondOrderTerms) on the transcription at its starting point: the
// constraint Jacobian (Linearize), the objective gradient and Hessian (DdpCost) and the constraint
// Hessians (SecondOrderTerms) against forward differences of Step and the costs. Returns the
// entries Ipopt flags (relative error > `tolerance`), one line each; empty when all agree.
std::vector<std::string> CheckDerivatives(const controllers::DdpDynamics& dynamics,
                                          const controllers::DdpCost& cost,
                                          const Eigen::VectorXd& control_lower,
                                          const Eigen::VectorXd& control_upper,
                                          const Eigen::VectorXd& x_init,
                                          const std::vector<Eigen::VectorXd>& controls,
                                          double tolerance = 1e-4);

}  // namespace sortie::peer
