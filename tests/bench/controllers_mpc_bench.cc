// Time per DDP / Stagewise-Newton iteration of the MPC problems of issue 10 (report, do not
// assert): the quadrotor (4.1) at N = 100, h = 0.02 s (the thesis framework's configuration,
// §4.1.4.4, goal < 1 ms) and the aerial manipulator (5.3)-(5.8) at N = 75 (goal < 2.5 ms).
//
// Each benchmark iteration is one Solve() with a budget of 1 or 3 DDP iterations (linearisation of
// all stages, backward pass (Algorithm 2), Armijo forward passes (Algorithm 3)) from the same warm
// start 1 s into a 2 m move, after the initial rollout. The time per DDP iteration is
// (t[budget 3] - t[budget 1]) / 2; t[budget 1] is one control tick with one iteration. Compare CPU
// time on a shared machine. The solver keeps its regularisation between calls, as in the MPC.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <vector>

#include "controllers/ddp_solver.h"
#include "controllers/mpc_aerial_manipulator_model.h"
#include "controllers/mpc_quadrotor_controller.h"
#include "controllers/mpc_quadrotor_model.h"
#include "controllers/mpc_tracking_cost.h"
#include "controllers/polynomial_reference.h"

namespace sortie::controllers {
namespace {

constexpr double kStep = 0.02;

struct Problem {
  std::vector<Eigen::VectorXd> warm_start;
  Eigen::VectorXd x0;
};

// Times `iterations` DDP iterations per benchmark iteration, resetting the warm start (untimed).
void RunIterations(benchmark::State& state, const DdpDynamics& model, const DdpCost& cost,
                   DdpSolver& solver, const Problem& problem) {
  int total_iterations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    solver.SetControls(problem.warm_start);
    state.ResumeTiming();
    const DdpResult result = solver.Solve(model, cost, problem.x0);
    benchmark::DoNotOptimize(result.cost);
    total_iterations += result.iterations;
  }
  state.counters["ddp_iterations"] =
      benchmark::Counter(total_iterations, benchmark::Counter::kAvgIterations);
}

MpcQuadrotorControllerConfig QuadrotorConfig() { return MpcQuadrotorControllerConfig{}; }

void BM_QuadrotorDdp(benchmark::State& state) {
  const int iterations = static_cast<int>(state.range(0));
  const bool newton = state.range(1) != 0;
  MpcQuadrotorControllerConfig config = QuadrotorConfig();
  MpcControllerConfig mpc = MpcQuadrotorController::MakeMpcConfig(config);
  mpc.solver.max_iterations = iterations;
  mpc.solver.relative_tolerance = 0.0;  // spend the whole budget
  mpc.solver.use_second_order_dynamics = newton;
  const MpcQuadrotorModel model(config.model, kStep);
  MpcTrackingCost cost(15, 4, mpc.horizon, mpc.weights, mpc.angle_indices);
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(2.0, 0.0, 1.0), 0.5);
  cost.SampleReference([&](double t, Eigen::VectorXd* x,
                           Eigen::VectorXd* u) { model.DesiredState(reference.Evaluate(t), x, u); },
                       1.0, kStep);
  Problem problem;
  problem.warm_start.assign(cost.desired_controls().begin(),
                            cost.desired_controls().begin() + mpc.horizon);
  problem.x0 = cost.desired_states()[0];
  problem.x0.head<3>() += Eigen::Vector3d(-0.1, 0.05, 0.05);
  DdpSolver solver(15, 4, mpc.horizon, mpc.solver);
  RunIterations(state, model, cost, solver, problem);
}
BENCHMARK(BM_QuadrotorDdp)
    ->ArgsProduct({{1, 3}, {0, 1}})
    ->ArgNames({"budget", "newton"})
    ->Unit(benchmark::kMicrosecond);

void BM_AerialManipulatorDdp(benchmark::State& state) {
  using M = MpcAerialManipulatorModel;
  const int iterations = static_cast<int>(state.range(0));
  const bool newton = state.range(1) != 0;
  constexpr int kHorizon = 75;
  const M model(MpcAerialManipulatorParameters{}, kStep);
  MpcTrackingWeights weights;
  weights.state = Eigen::VectorXd::Constant(M::kStateDim, 0.1);
  weights.state.head<3>().setConstant(20.0);
  weights.state.segment<2>(M::kJoint).setConstant(10.0);
  weights.state(M::kThrustGain) = 0.0;
  weights.terminal = 10.0 * weights.state;
  weights.control = Eigen::VectorXd::Constant(M::kControlDim, 0.5);
  weights.control(0) = 0.005;
  MpcTrackingCost cost(M::kStateDim, M::kControlDim, kHorizon, weights,
                       {M::kEuler + 2, M::kEulerCommand + 2});
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(2.0, 0.0, 1.0), 0.5);
  cost.SampleReference(
      [&](double t, Eigen::VectorXd* x, Eigen::VectorXd* u) {
        model.DesiredState(reference.Evaluate(t), Eigen::Vector2d(0.5, -0.3), 0.2, x, u);
      },
      1.0, kStep);
  DdpConfig config;
  config.max_iterations = iterations;
  config.relative_tolerance = 0.0;
  config.use_second_order_dynamics = newton;
  Eigen::VectorXd lower(6), upper(6);
  lower << 5.0, -3.0, -3.0, -1.5, -0.7, -0.7;
  upper << 95.0, 3.0, 3.0, 1.5, 0.7, 0.7;
  config.control_lower = lower;
  config.control_upper = upper;
  Problem problem;
  problem.warm_start.assign(cost.desired_controls().begin(),
                            cost.desired_controls().begin() + kHorizon);
  problem.x0 = cost.desired_states()[0];
  problem.x0.head<3>() += Eigen::Vector3d(-0.1, 0.05, 0.05);
  problem.x0.segment<2>(M::kJoint).setZero();
  DdpSolver solver(M::kStateDim, M::kControlDim, kHorizon, config);
  RunIterations(state, model, cost, solver, problem);
}
BENCHMARK(BM_AerialManipulatorDdp)
    ->ArgsProduct({{1, 3}, {0, 1}})
    ->ArgNames({"budget", "newton"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sortie::controllers
