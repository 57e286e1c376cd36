// CPU time per control tick of the MPC tracker of §6.3.2 in closed loop (report, do not assert):
// MpcQuadrotorController flies a 2 m rest-to-rest polynomial move (then 1 s of hover) on the RK4
// closed-loop model (4.1), one Compute() per tick of h, and the flight restarts when it ends.
// Each benchmark iteration is one tick (the plant step is not timed).
//
// Arguments: the tick h in ms (the model's time step: 20 ms is the old 50 Hz loop, 10 ms the
// thesis's 100 Hz), the iteration budget per tick, and first-order DDP (newton 0) or Stagewise
// Newton (newton 1). Counters: DDP iterations per tick, and the fraction of solves that met the
// solver's convergence test (ddp_solver.h) within the budget.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>

#include "controllers/closed_loop_quadrotor_model.h"
#include "controllers/mpc_quadrotor_controller.h"
#include "controllers/polynomial_reference.h"
#include "controllers/types.h"

namespace sortie::controllers {
namespace {

void BM_MpcTick(benchmark::State& state) {
  MpcQuadrotorControllerConfig config;
  config.time_step = 1e-3 * static_cast<double>(state.range(0));
  config.horizon = static_cast<int>(std::lround(2.0 / config.time_step));      // a 2 s horizon...
  if (state.range(3) != 0) config.horizon = static_cast<int>(state.range(3));  // ...or N given
  config.iterations_per_tick = static_cast<int>(state.range(1));
  config.stagewise_newton = state.range(2) != 0;
  MpcQuadrotorController controller(config);
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(2.0, 0.5, 1.2), 0.5);
  const double h = config.time_step;
  const int ticks_per_flight = static_cast<int>(std::lround((reference.Duration() + 1.0) / h));
  ClosedLoopQuadrotorModel plant;
  auto restart = [&] {
    QuadrotorState start;
    start.position = reference.Evaluate(0.0).position;
    plant.Reset(start);
    controller.Reset();
  };
  restart();
  int tick = 0;
  std::int64_t solves = 0, converged = 0, iterations = 0;
  for (auto _ : state) {
    const MpcQuadrotorControllerOutput output =
        controller.Compute(plant.state(), reference, tick * h);
    benchmark::DoNotOptimize(output.command.thrust);
    state.PauseTiming();
    ++solves;
    iterations += output.solver.iterations;
    if (output.solver.status == DdpStatus::kConverged) ++converged;
    plant.Step(output.command, h);
    if (++tick == ticks_per_flight) {
      tick = 0;
      restart();
    }
    state.ResumeTiming();
  }
  state.counters["ddp_iterations"] =
      static_cast<double>(iterations) / static_cast<double>(std::max<std::int64_t>(solves, 1));
  state.counters["converged_fraction"] =
      static_cast<double>(converged) / static_cast<double>(std::max<std::int64_t>(solves, 1));
}
// {h ms, budget, newton, N (0: 2 s / h)}: the old loop (50 Hz, N = 100, one DDP iteration), and
// 100 Hz with N = 100 (1 s) and N = 200 (2 s), first-order and Stagewise Newton, 10 iterations.
BENCHMARK(BM_MpcTick)
    ->Args({20, 1, 0, 100})
    ->Args({10, 10, 0, 100})
    ->Args({10, 10, 1, 100})
    ->Args({10, 10, 1, 200})
    ->ArgNames({"h_ms", "budget", "newton", "N"})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0);

}  // namespace
}  // namespace sortie::controllers
