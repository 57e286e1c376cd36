// Cost of one control step and of one reference evaluation (ns per call).
//   build-ctrl/tests/bench/controllers_bench --benchmark_filter=.
#include <benchmark/benchmark.h>

#include "controllers/acceleration_controller.h"
#include "controllers/arm_controller.h"
#include "controllers/closed_loop_quadrotor_model.h"
#include "controllers/controller_status_monitor.h"
#include "controllers/poke_reference.h"
#include "controllers/polynomial_reference.h"
#include "controllers/thrust_gain_estimator.h"

namespace sortie::controllers {
namespace {

void BM_AccelerationControllerStep(benchmark::State& bench) {
  const AccelerationController controller;
  QuadrotorState state;
  state.position = {0.1, -0.2, 1.0};
  state.euler_angles = {0.02, -0.01, 0.7};
  ReferencePoint reference;
  reference.position = {0.3, 0.0, 1.1};
  reference.acceleration = {0.5, 0.1, 0.0};
  for (auto _ : bench) {
    benchmark::DoNotOptimize(state);
    benchmark::DoNotOptimize(controller.Compute(state, reference));
  }
}
BENCHMARK(BM_AccelerationControllerStep);

// Everything one tick of the tracker does: reference, controller, status, thrust-gain update.
void BM_TrackerTick(benchmark::State& bench) {
  const AccelerationController controller;
  ControllerStatusMonitor monitor;
  monitor.Activate();
  ThrustGainEstimator estimator;
  const PolynomialReference reference =
      PolynomialReference::RestToRest(Eigen::Vector3d(0, 0, 1), 0.0, Eigen::Vector3d(2, 0, 1), 0.5);
  QuadrotorState state;
  state.position = {0.0, 0.0, 1.0};
  double t = 0.0;
  for (auto _ : bench) {
    const ReferencePoint point = reference.Evaluate(t);
    const AccelerationControllerOutput out = controller.Compute(state, point);
    monitor.Update(0.01, state, point, reference.Finished(t), out.saturation.any(),
                   out.input_valid);
    estimator.Update(0.01, out.command.thrust, state.euler_angles, Eigen::Vector3d::Zero());
    benchmark::DoNotOptimize(out);
    t = t > 5.0 ? 0.0 : t + 0.01;
  }
}
BENCHMARK(BM_TrackerTick);

void BM_PolynomialReferenceEvaluate(benchmark::State& bench) {
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0, 0, 1), 0.0, Eigen::Vector3d(2, 1, 1.5), 0.5);
  double t = 0.0;
  for (auto _ : bench) {
    benchmark::DoNotOptimize(reference.Evaluate(t));
    t = t > 5.0 ? 0.0 : t + 0.001;
  }
}
BENCHMARK(BM_PolynomialReferenceEvaluate);

void BM_PolynomialReferencePlan(benchmark::State& bench) {
  Eigen::Vector3d goal(2.0, 1.0, 1.5);
  for (auto _ : bench) {
    benchmark::DoNotOptimize(goal);
    benchmark::DoNotOptimize(
        PolynomialReference::RestToRest(Eigen::Vector3d(0, 0, 1), 0.0, goal, 0.5));
  }
}
BENCHMARK(BM_PolynomialReferencePlan);

void BM_PokeReferenceEvaluate(benchmark::State& bench) {
  const PokeReference poke(Eigen::Vector3d(1, 0, 1), Eigen::Vector3d::UnitX(), 0.0);
  double t = 0.0;
  for (auto _ : bench) {
    benchmark::DoNotOptimize(poke.Evaluate(t));
    t += 0.001;
  }
}
BENCHMARK(BM_PokeReferenceEvaluate);

void BM_ArmControllerStep(benchmark::State& bench) {
  const ArmController controller;
  const Eigen::Vector2d q(0.3, 0.9), goal(0.38, -0.3);
  for (auto _ : bench) {
    benchmark::DoNotOptimize(controller.Compute(q, goal, 0.01));
  }
}
BENCHMARK(BM_ArmControllerStep);

void BM_ClosedLoopModelStep10ms(benchmark::State& bench) {
  ClosedLoopQuadrotorModel model;
  model.Reset(QuadrotorState{});
  RpytCommand hover;
  hover.thrust = kGravity / model.config().thrust_gain;
  for (auto _ : bench) {
    model.Step(hover, 0.01);
    benchmark::DoNotOptimize(model.time());
  }
}
BENCHMARK(BM_ClosedLoopModelStep10ms);

}  // namespace
}  // namespace sortie::controllers
