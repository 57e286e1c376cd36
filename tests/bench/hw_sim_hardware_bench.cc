// Throughput of the simulated robot: one SimHardware::Step (1 ms of sim time) with every driver,
// hovering with the arm folded under the nose.
#include <benchmark/benchmark.h>

#include "hw/sim/sim_hardware.h"
#include "tests/hw/sim/sim_hardware_test_world.h"

namespace sortie::hw::sim {
namespace {

void BM_SimHardwareStep(benchmark::State& state) {
  SimHardwareConfig config;
  config.initial_joints = config.arm.folded_right;
  SimHardware hardware(testing::TestWorld(), 1, config);
  hardware.autopilot().EnableComputerControl();
  hardware.autopilot().Takeoff();
  for (auto _ : state) hardware.Step();
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimHardwareStep);

// The same with every effect of world/plant.h on (drag, ground effect, downwash, magnet,
// turbulence, sensor latency, attitude bias, motor lag, battery sag, pinhole camera with PnP).
void BM_SimHardwareStepFullPlant(benchmark::State& state) {
  SimHardwareConfig config;
  config.initial_joints = config.arm.folded_right;
  world::WorldDescription world = testing::TestWorld();
  world.plant = world::PlantDescription::AllEnabled();
  SimHardware hardware(world, 1, config);
  hardware.autopilot().EnableComputerControl();
  hardware.autopilot().Takeoff();
  for (auto _ : state) hardware.Step();
  state.SetItemsProcessed(state.iterations());
  state.counters["real_time_factor"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * hardware.simulation().time_step(),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimHardwareStepFullPlant);

}  // namespace
}  // namespace sortie::hw::sim
