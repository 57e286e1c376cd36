// Bullet (world/Simulation) and MuJoCo (the peer scene, mujoco_scene.h) stepping the same
// warehouse scene from the same world file, in one run so that their ratio is measured under the
// same machine load (issue 22, item 4). Each benchmark is one 1 ms physics step; the
// real_time_factor counter is simulated seconds per wall second.
//   Robot:       the quadrotor and arm alone (the world's packages removed), hovering under a
//                constant thrust equal to its weight and held level by a PD torque
//                (LevellingTorque, computed alike for both engines), the shoulder moving between
//                0.3 and 0.5 rad every 2 s, teleported back to its start every 4 s
//                (BM_WarehouseStep's script).
//   Packages:    the same with the world's four packages resting on the table (Bullet lets them
//                sleep after 2 s, as in a trial; MuJoCo 2.2 has no sleeping).
// The Bullet benchmarks step Bullet every step (free flight off); BM_FreeFlight* are the same
// scenes under sortie's default, the analytic free flight (their analytic_fraction counter).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>

#include "tests/peer/mujoco/mujoco_scene.h"
#include "world/simulation.h"
#include "world/world_file.h"

namespace sortie::peer {
namespace {

const Eigen::Vector3d kStart{-1.0, 0.0, 1.2};

world::WorldDescription Warehouse(bool packages) {
  world::WorldDescription world = world::LoadWorldFile(std::filesystem::path(SORTIE_SOURCE_DIR) /
                                                       "missions/worlds/warehouse.toml");
  world.start_pose = world::MakePose(kStart);
  if (!packages) world.packages.clear();
  return world;
}

// `free_flight`: false, Bullet steps every step (the engine compared with MuJoCo); true, the
// default SimulationConfig, whose analytic free flight (world/free_flight.h) flies the steps in
// which no contact can occur (all of them here once the packages sleep).
void BulletStep(benchmark::State& state, bool packages, bool free_flight = false) {
  const world::WorldDescription world = Warehouse(packages);
  world::SimulationConfig config;
  config.free_flight = free_flight;
  world::Simulation sim(world, config, 0.3, 0.2);
  const double weight = sim.RobotMass() * world.gravity;
  int step = 0;
  for (auto _ : state) {
    if (step % 2000 == 0) sim.SetJointTargets(0.3 + 0.2 * ((step / 2000) % 2), 0.2);
    StepLevelled(sim, world.robot, weight);
    ++step;
    if (step % 4000 == 0) {
      sim.SetQuadrotorState(
          {world::MakePose(kStart), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
    }
  }
  state.counters["real_time_factor"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sim.time_step(), benchmark::Counter::kIsRate);
  state.counters["analytic_fraction"] =
      static_cast<double>(sim.free_flight_steps()) / static_cast<double>(std::max(1, step));
}

void MujocoStep(benchmark::State& state, bool packages) {
  const world::WorldDescription world = Warehouse(packages);
  MujocoScene scene(world, 0.3, 0.2);
  scene.SetThrust(scene.RobotMass() * world.gravity);
  int step = 0;
  for (auto _ : state) {
    if (step % 2000 == 0) scene.SetJointTargets(0.3 + 0.2 * ((step / 2000) % 2), 0.2);
    scene.Step();
    ++step;
    if (step % 4000 == 0) scene.ResetQuadrotor(kStart);
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * scene.model().opt.timestep,
                         benchmark::Counter::kIsRate);
}

void BM_BulletRobot(benchmark::State& state) { BulletStep(state, false); }
void BM_MujocoRobot(benchmark::State& state) { MujocoStep(state, false); }
void BM_BulletRobotAndPackages(benchmark::State& state) { BulletStep(state, true); }
void BM_FreeFlightRobot(benchmark::State& state) { BulletStep(state, false, true); }
void BM_FreeFlightRobotAndPackages(benchmark::State& state) { BulletStep(state, true, true); }
void BM_MujocoRobotAndPackages(benchmark::State& state) { MujocoStep(state, true); }
BENCHMARK(BM_BulletRobot);
BENCHMARK(BM_MujocoRobot);
BENCHMARK(BM_BulletRobotAndPackages);
BENCHMARK(BM_MujocoRobotAndPackages);
BENCHMARK(BM_FreeFlightRobot);
BENCHMARK(BM_FreeFlightRobotAndPackages);

}  // namespace
}  // namespace sortie::peer
