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
#include <benchmark/benchmark.h>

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

void BulletStep(benchmark::State& state, bool packages) {
  const world::WorldDescription world = Warehouse(packages);
  world::Simulation sim(world, {}, 0.3, 0.2);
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
void BM_MujocoRobotAndPackages(benchmark::State& state) { MujocoStep(state, true); }
BENCHMARK(BM_BulletRobot);
BENCHMARK(BM_MujocoRobot);
BENCHMARK(BM_BulletRobotAndPackages);
BENCHMARK(BM_MujocoRobotAndPackages);

}  // namespace
}  // namespace sortie::peer
