// Time to equal cost, DDP vs Ipopt (issue 10; report, do not assert): the MPC problems of
// controllers_mpc_bench.cc (quadrotor (4.1) at N = 100, h = 0.02 s; aerial manipulator
// (5.3)-(5.8) at N = 75; warm start 1 s into a 2 m move, x0 displaced) solved by the DDP MPC's
// solver and by Ipopt on the direct multiple-shooting transcription (tests/peer), the peer a user
// would pick instead. AerialManipulatorUnclamped is the manipulator with the joint-rate clamp
// (5.7) out of reach (100 rad/s): at 0.7 rad/s the clamp is active at the optimum, the NLP's
// dynamics constraints are not differentiable there, and Ipopt does not converge.
//
// Once per problem (untimed) DDP and Stagewise Newton run to convergence; J* is the lower of the
// two costs. "To 1%" means: DDP with the smallest iteration budget whose cost is <= 1.01 J*, and
// Ipopt stopped by its intermediate callback at the first iterate with objective <= 1.01 J* and
// constraint violation <= 1e-6 (both from the same warm start: the reference controls, rolled out
// for Ipopt's initial states).
//
//   BM_DdpVsIpopt_Ddp/<problem>/newton:n    time of that DDP solve (n = 1: Stagewise Newton);
//                                           ddp_iterations, cost_gap = J / J* - 1
//   BM_DdpVsIpopt_Ipopt/<problem>/hessian:h time of that Ipopt solve (h = 1 exact Lagrangian
//                                           Hessian, 0 limited-memory quasi-Newton), with counters
//     reached_target     1 if Ipopt got within 1% of J* at violation <= 1e-6 (else the time is
//                        that of the whole failed run)
//     ipopt_iterations   Ipopt iterations to 1% of J*; cost_gap J / J* - 1 there
//     converged_*        Ipopt run to its tolerance (1e-8): status (0 solved, -1 max_iter,
//                        -2 restoration failed), gap (J_ipopt - J*) / J*, violation, iterations
//     ddp_cpu_us         DDP (Gauss-Newton, the MPC's default) to 1% of J*, thread CPU time,
//                        median of 51 solves measured before the timed loop; newton_cpu_us the
//                        same for Stagewise Newton
//     ipopt_cpu_us       Ipopt to 1% of J*, thread CPU time, mean over the timed loop
//     ratio_vs_ddp       ipopt_cpu_us / ddp_cpu_us (and ratio_vs_newton)
// Both solvers are single-threaded (Ipopt 3.11 with sequential MUMPS); compare CPU times on a
// shared machine. Solver objects (DdpSolver, the initialised IpoptApplication) are built outside
// the timed region; Ipopt's time includes building its NLP (warm-start rollout, sparsity probe).
#include <benchmark/benchmark.h>
#include <time.h>

#include <Eigen/Core>
#include <algorithm>
#include <utility>
#include <vector>

#include "controllers/ddp_solver.h"
#include "tests/peer/ipopt_multiple_shooting.h"
#include "tests/peer/mpc_peer_problems.h"

namespace sortie::peer {
namespace {

constexpr double kTargetFactor = 1.01;  // "within 1% of J*"
constexpr double kTargetViolation = 1e-6;
constexpr int kReferenceIterations = 500;
constexpr int kTimingRepetitions = 51;

double ThreadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

controllers::DdpConfig DdpConfigFor(const MpcPeerProblem& problem, bool newton, int budget) {
  controllers::DdpConfig config = problem.solver;
  config.max_iterations = budget;
  config.use_second_order_dynamics = newton;
  return config;
}

// Median thread CPU time of DDP from the warm start with `budget` iterations.
double MedianDdpSeconds(const MpcPeerProblem& problem, bool newton, int budget) {
  controllers::DdpSolver solver(problem.dynamics->StateDim(), problem.dynamics->ControlDim(),
                                problem.horizon, DdpConfigFor(problem, newton, budget));
  std::vector<double> seconds;
  for (int repetition = 0; repetition < kTimingRepetitions; ++repetition) {
    solver.SetControls(problem.warm_start);
    solver.ResetRegularization();
    const double start = ThreadCpuSeconds();
    const controllers::DdpResult result =
        solver.Solve(*problem.dynamics, *problem.cost, problem.x0);
    seconds.push_back(ThreadCpuSeconds() - start);
    benchmark::DoNotOptimize(result.cost);
  }
  std::nth_element(seconds.begin(), seconds.begin() + kTimingRepetitions / 2, seconds.end());
  return seconds[kTimingRepetitions / 2];
}

// What the timed loops compare against, computed once per problem.
struct Reference {
  MpcPeerProblem problem;
  double optimal_cost = 0.0;     // J*
  int ddp_budget[2] = {-1, -1};  // [newton] iterations to 1% of J*
  double ddp_seconds[2] = {0.0, 0.0};
  // Ipopt run to its tolerance, [exact Hessian].
  double ipopt_converged_cost[2] = {0.0, 0.0};
  double ipopt_converged_violation[2] = {0.0, 0.0};
  int ipopt_converged_iterations[2] = {0, 0};
  int ipopt_converged_status[2] = {0, 0};
};

Reference MakeReference(MpcPeerProblem problem) {
  Reference reference;
  reference.problem = std::move(problem);
  const MpcPeerProblem& p = reference.problem;
  const double ddp = SolveWithDdp(p, false, kReferenceIterations, 1e-12).result.cost;
  const double newton = SolveWithDdp(p, true, kReferenceIterations, 1e-12).result.cost;
  reference.optimal_cost = std::min(ddp, newton);
  for (int newton_index = 0; newton_index < 2; ++newton_index) {
    const int budget =
        DdpIterationsToReach(p, newton_index == 1, kTargetFactor * reference.optimal_cost);
    reference.ddp_budget[newton_index] = budget;
    if (budget >= 0) {
      reference.ddp_seconds[newton_index] = MedianDdpSeconds(p, newton_index == 1, budget);
    }
  }
  for (int exact = 0; exact < 2; ++exact) {
    IpoptMultipleShootingOptions options;
    options.exact_hessian = exact == 1;
    const IpoptMultipleShootingResult converged =
        SolveMultipleShooting(*p.dynamics, *p.cost, p.solver.control_lower, p.solver.control_upper,
                              p.x0, p.warm_start, options);
    reference.ipopt_converged_cost[exact] = converged.cost;
    reference.ipopt_converged_violation[exact] = converged.constraint_violation;
    reference.ipopt_converged_iterations[exact] = converged.iterations;
    reference.ipopt_converged_status[exact] = converged.ipopt_status;
  }
  return reference;
}

const Reference& QuadrotorReference() {
  static const Reference reference = MakeReference(MakeQuadrotorProblem());
  return reference;
}

const Reference& AerialManipulatorReference() {
  static const Reference reference = MakeReference(MakeAerialManipulatorProblem());
  return reference;
}

// The same problem with the joint-rate clamp (5.7) out of reach (100 rad/s): a smooth NLP.
const Reference& AerialManipulatorUnclampedReference() {
  static const Reference reference = [] {
    controllers::MpcAerialManipulatorParameters parameters;
    parameters.joint_rate_max.setConstant(100.0);
    return MakeReference(MakeAerialManipulatorProblem(parameters));
  }();
  return reference;
}

void SetCommonCounters(benchmark::State& state, const Reference& reference, double cost) {
  state.counters["optimal_cost"] = reference.optimal_cost;
  state.counters["cost_gap"] = cost / reference.optimal_cost - 1.0;
}

void DdpToOnePercent(benchmark::State& state, const Reference& reference) {
  const bool newton = state.range(0) != 0;
  const MpcPeerProblem& problem = reference.problem;
  const int budget = reference.ddp_budget[newton ? 1 : 0];
  if (budget < 0) {
    state.SkipWithError("DDP did not reach 1% of J*");
    return;
  }
  controllers::DdpSolver solver(problem.dynamics->StateDim(), problem.dynamics->ControlDim(),
                                problem.horizon, DdpConfigFor(problem, newton, budget));
  double cost = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    solver.SetControls(problem.warm_start);
    solver.ResetRegularization();
    state.ResumeTiming();
    const controllers::DdpResult result =
        solver.Solve(*problem.dynamics, *problem.cost, problem.x0);
    // Only the const overload: DoNotOptimize(double&) ("+m,r") left garbage in `cost` with
    // GCC 12 and Google Benchmark 1.7.1 here.
    benchmark::DoNotOptimize(result);
    cost = result.cost;
  }
  SetCommonCounters(state, reference, cost);
  state.counters["ddp_iterations"] = budget;
}

void IpoptToOnePercent(benchmark::State& state, const Reference& reference) {
  const bool exact = state.range(0) != 0;
  const MpcPeerProblem& problem = reference.problem;
  IpoptMultipleShootingOptions options;
  options.exact_hessian = exact;
  options.stop_objective = kTargetFactor * reference.optimal_cost;
  options.stop_violation = kTargetViolation;
  IpoptMultipleShootingSolver solver(options);
  IpoptMultipleShootingResult result;
  double cpu_seconds = 0.0;
  for (auto _ : state) {
    const double start = ThreadCpuSeconds();
    result = solver.Solve(*problem.dynamics, *problem.cost, problem.solver.control_lower,
                          problem.solver.control_upper, problem.x0, problem.warm_start);
    cpu_seconds += ThreadCpuSeconds() - start;
    benchmark::DoNotOptimize(std::as_const(result));
  }
  const double ipopt_seconds = cpu_seconds / static_cast<double>(state.iterations());
  const int index = exact ? 1 : 0;
  SetCommonCounters(state, reference, result.cost);
  // 0: Ipopt ended (max_iter, failure) without an iterate within 1% of J* at violation <= 1e-6;
  // the time is then that of the whole failed run and no ratio is reported.
  state.counters["reached_target"] = result.stopped_at_target ? 1.0 : 0.0;
  state.counters["ipopt_iterations"] = result.iterations;
  state.counters["violation"] = result.constraint_violation;
  state.counters["converged_status"] = reference.ipopt_converged_status[index];
  state.counters["converged_gap"] =
      reference.ipopt_converged_cost[index] / reference.optimal_cost - 1.0;
  state.counters["converged_violation"] = reference.ipopt_converged_violation[index];
  state.counters["converged_iterations"] = reference.ipopt_converged_iterations[index];
  state.counters["ddp_cpu_us"] = 1e6 * reference.ddp_seconds[0];
  state.counters["newton_cpu_us"] = 1e6 * reference.ddp_seconds[1];
  state.counters["ipopt_cpu_us"] = 1e6 * ipopt_seconds;
  if (result.stopped_at_target && reference.ddp_seconds[0] > 0.0) {
    state.counters["ratio_vs_ddp"] = ipopt_seconds / reference.ddp_seconds[0];
  }
  if (result.stopped_at_target && reference.ddp_seconds[1] > 0.0) {
    state.counters["ratio_vs_newton"] = ipopt_seconds / reference.ddp_seconds[1];
  }
}

using ReferenceFunction = const Reference& (*)();

void BM_DdpVsIpopt_Ddp(benchmark::State& state, ReferenceFunction reference) {
  DdpToOnePercent(state, reference());
}
void BM_DdpVsIpopt_Ipopt(benchmark::State& state, ReferenceFunction reference) {
  IpoptToOnePercent(state, reference());
}

BENCHMARK_CAPTURE(BM_DdpVsIpopt_Ddp, Quadrotor, &QuadrotorReference)
    ->ArgNames({"newton"})
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DdpVsIpopt_Ipopt, Quadrotor, &QuadrotorReference)
    ->ArgNames({"hessian"})
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DdpVsIpopt_Ddp, AerialManipulator, &AerialManipulatorReference)
    ->ArgNames({"newton"})
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DdpVsIpopt_Ipopt, AerialManipulator, &AerialManipulatorReference)
    ->ArgNames({"hessian"})
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DdpVsIpopt_Ddp, AerialManipulatorUnclamped,
                  &AerialManipulatorUnclampedReference)
    ->ArgNames({"newton"})
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DdpVsIpopt_Ipopt, AerialManipulatorUnclamped,
                  &AerialManipulatorUnclampedReference)
    ->ArgNames({"hessian"})
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sortie::peer
