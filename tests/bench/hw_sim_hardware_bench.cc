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

}  // namespace
}  // namespace sortie::hw::sim
