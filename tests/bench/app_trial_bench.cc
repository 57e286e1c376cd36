// A whole simulated trial (issue 22): the shipped pick_place mission on the shipped warehouse
// world with its realistic plant, seed 1, no faults, trace kept and samples at 50 Hz, exactly as
// one trial of `sortie run missions/pick_place.mission` (the database write excepted). One
// iteration is one trial; the counters are
//   real_time_factor  simulated seconds per CPU second of this thread (the goal is per core),
//   sim_s             simulated seconds of the trial,
//   steps             physics steps of the trial.
//   free_flight       the fraction of those steps flown analytically
//   (SimulationConfig::free_flight).
// BM_PickPlaceTrial runs the default SimulationConfig; BM_PickPlaceTrialFreeFlight/ON the same
// with analytic free flight off (0) and on (1); BM_PickPlaceTrialConfig/STEP_US/ITERATIONS
// the same trial with another physics step and solver iteration count, for the cost side of the
// accuracy trade (tests/app/trials/physics_accuracy_test.cc holds the accuracy side). Where the
// CPU time goes inside a trial (physics, sensors, controllers, behaviours, trace, database):
// tests/bench/trial_profile.sh.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "app/cli/run_support.h"
#include "app/trials/trial_runner.h"

namespace sortie::app {
namespace {

struct Loaded {
  LoadedRun run;
  TrialSetup setup;
};

std::unique_ptr<Loaded> LoadPickPlace() {
  auto loaded = std::make_unique<Loaded>();
  std::ostringstream err;
  if (!LoadRun(std::string(SORTIE_SOURCE_DIR) + "/missions/pick_place.mission", "", "", err,
               &loaded->run)) {
    std::cerr << err.str();
    return nullptr;
  }
  TrialSetup& setup = loaded->setup;
  setup.model = &*loaded->run.check.result.model;
  setup.vocabulary = &*loaded->run.check.vocabulary;
  setup.world = loaded->run.world;
  setup.octree = loaded->run.octree;
  std::string script_error;
  setup.operator_script = UnattendedOperatorScript(*setup.model, "", &script_error).value();
  setup.sample_rate_hz = 50.0;  // `sortie run`'s default --samples
  return loaded;
}

// The simulation's step counts at the last mission tick.
class StepCounter final : public TrialWatcher {
 public:
  void Attach(dsl::Engine&) override {}
  void OnTick(const TrialTick& tick) override {
    steps = tick.hardware.simulation().step_count();
    free_flight_steps = tick.hardware.simulation().free_flight_steps();
  }
  std::int64_t steps = 0, free_flight_steps = 0;
};

void RunTrials(benchmark::State& state, const world::SimulationConfig& physics) {
  std::unique_ptr<Loaded> loaded = LoadPickPlace();
  if (!loaded) {
    state.SkipWithError("pick_place.mission did not load");
    return;
  }
  loaded->setup.hardware.simulation = physics;
  StepCounter counter;
  loaded->setup.watcher = &counter;
  double sim_s = 0.0;
  bool success = true;
  for (auto _ : state) {
    const TrialResult result = RunTrial(loaded->setup, 1);
    sim_s = result.sim_time;
    success = success && result.outcome == TrialOutcome::kSuccess;
    benchmark::DoNotOptimize(result);
  }
  // kIsRate divides by the CPU time (the benchmark's default timer): simulated s per CPU s.
  state.counters["real_time_factor"] = benchmark::Counter(
      sim_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["sim_s"] = sim_s;
  state.counters["steps"] = sim_s / physics.time_step;
  state.counters["success"] = success ? 1.0 : 0.0;
  state.counters["free_flight"] =
      counter.steps > 0 ? static_cast<double>(counter.free_flight_steps) / counter.steps : 0.0;
}

void BM_PickPlaceTrial(benchmark::State& state) { RunTrials(state, {}); }
BENCHMARK(BM_PickPlaceTrial)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_PickPlaceTrialFreeFlight(benchmark::State& state) {
  world::SimulationConfig physics;
  physics.free_flight = state.range(0) != 0;
  RunTrials(state, physics);
}
BENCHMARK(BM_PickPlaceTrialFreeFlight)
    ->ArgName("on")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

void BM_PickPlaceTrialConfig(benchmark::State& state) {
  world::SimulationConfig physics;
  physics.time_step = static_cast<double>(state.range(0)) * 1e-6;
  physics.solver_iterations = static_cast<int>(state.range(1));
  RunTrials(state, physics);
}
BENCHMARK(BM_PickPlaceTrialConfig)
    ->ArgNames({"step_us", "iterations"})
    ->Args({1000, 20})
    ->Args({1000, 10})
    ->Args({2000, 20})
    ->Args({2000, 10})
    ->Args({4000, 10})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace sortie::app
