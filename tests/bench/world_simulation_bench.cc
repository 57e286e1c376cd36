// Physics and collision benchmarks of world/: ns per physics step of the warehouse scene
// (quadrotor + arm + four packages, real-time factor as a counter), and clearance of a
// 100-sample trajectory against the primitive world and against a ~100k-voxel OctoMap.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "world/collision_world.h"
#include "world/octree_builder.h"
#include "world/simulation.h"
#include "world/world_file.h"

namespace sortie::world {
namespace {

WorldDescription Warehouse() {
  return LoadWorldFile(std::filesystem::path(SORTIE_SOURCE_DIR) / "missions/worlds/warehouse.toml");
}

// Hovering with a constant wrench (drifting slowly) and the arm moving: the robot's bodies are
// active, the packages rest on the table (asleep after two seconds, as in a real trial).
void BM_WarehouseStep(benchmark::State& state) {
  const WorldDescription world = Warehouse();
  WorldDescription airborne = world;
  airborne.start_pose = MakePose({-1.0, 0.0, 1.2});
  Simulation sim(airborne, {}, 0.3, 0.2);
  sim.SetRotorWrench(sim.RobotMass() * world.gravity, Eigen::Vector3d::Zero());
  int step = 0;
  for (auto _ : state) {
    if (step % 2000 == 0) sim.SetJointTargets(0.3 + 0.2 * ((step / 2000) % 2), 0.2);
    sim.Step();
    ++step;
    if (step % 4000 == 0) sim.SetQuadrotorState({MakePose({-1.0, 0.0, 1.2}), {}, {}});
  }
  state.counters["real_time_factor"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sim.time_step(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WarehouseStep);

// The same with every package awake (sleeping disabled): the worst case.
void BM_WarehouseStepNoSleeping(benchmark::State& state) {
  WorldDescription world = Warehouse();
  world.start_pose = MakePose({-1.0, 0.0, 1.2});
  SimulationConfig config;
  config.enable_sleeping = false;
  Simulation sim(world, config, 0.3, 0.2);
  sim.SetRotorWrench(sim.RobotMass() * world.gravity, Eigen::Vector3d::Zero());
  int step = 0;
  for (auto _ : state) {
    sim.Step();
    if (++step % 4000 == 0) sim.SetQuadrotorState({MakePose({-1.0, 0.0, 1.2}), {}, {}});
  }
  state.counters["real_time_factor"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sim.time_step(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WarehouseStepNoSleeping);

// 100 samples from the start towards the table, passing between the crate and the pillar.
std::vector<RobotConfiguration> Trajectory() {
  std::vector<RobotConfiguration> samples;
  for (int i = 0; i < 100; ++i) {
    const double s = i / 99.0;
    RobotConfiguration config;
    config.body_pose = MakePose({-1.0 + 1.2 * s, -0.2 - 0.6 * s, 1.0 + 0.2 * s}, 0.0, 0.0, 0.3 * s);
    config.shoulder = 0.4;
    config.elbow = 0.3 * s;
    samples.push_back(config);
  }
  return samples;
}

void BM_ClearancePrimitives(benchmark::State& state) {
  const CollisionWorld world(Warehouse(), nullptr);
  const std::vector<RobotConfiguration> samples = Trajectory();
  for (auto _ : state) {
    const ClearanceResult result = world.Clearance(samples, 0.1);
    if (!result.clear) state.SkipWithError("trajectory expected clear");
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_ClearancePrimitives)->Unit(benchmark::kMicrosecond);

// About 100k occupied voxels at 5 cm: the room's walls and floor, a grid of pillars and shelves.
std::shared_ptr<const octomap::OcTree> BigOctree() {
  std::vector<StaticObject> objects;
  auto add = [&objects](const Shape& shape, const Eigen::Vector3d& position) {
    objects.push_back({"voxels", shape, MakePose(position), 0.8});
  };
  add(Shape::Box({6.0, 6.0, 0.1}), {0.0, 0.0, -0.05});
  add(Shape::Box({0.1, 6.0, 3.0}), {3.05, 0.0, 1.5});
  add(Shape::Box({0.1, 6.0, 3.0}), {-3.05, 0.0, 1.5});
  add(Shape::Box({6.0, 0.1, 3.0}), {0.0, 3.05, 1.5});
  add(Shape::Box({6.0, 0.1, 3.0}), {0.0, -3.05, 1.5});
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) {
      add(Shape::Cylinder(0.15, 3.0), {-2.2 + 1.2 * i, 1.2 + 0.6 * j, 1.5});
    }
  }
  add(Shape::Box({1.0, 0.4, 1.8}), {1.8, -2.4, 0.9});
  add(Shape::Box({0.6, 0.6, 0.6}), {-2.0, -2.0, 0.3});
  return BuildOctree(objects, 0.05);
}

void BM_ClearanceOctomap(benchmark::State& state) {
  WorldDescription empty;
  empty.room.walls = false;
  const std::shared_ptr<const octomap::OcTree> tree = BigOctree();
  const CollisionWorld world(empty, tree);
  const std::vector<RobotConfiguration> samples = Trajectory();
  QueryOptions options;
  options.include_floor = false;  // the octree's own floor
  for (auto _ : state) {
    const ClearanceResult result = world.Clearance(samples, 0.1, options);
    if (!result.clear) state.SkipWithError("trajectory expected clear");
    benchmark::DoNotOptimize(result);
  }
  state.counters["occupied_voxels"] = static_cast<double>(CountOccupiedCells(*tree));
}
BENCHMARK(BM_ClearanceOctomap)->Unit(benchmark::kMicrosecond);

void BM_DistanceOctomap(benchmark::State& state) {
  WorldDescription empty;
  empty.room.walls = false;
  const CollisionWorld world(empty, BigOctree());
  const std::vector<RobotConfiguration> samples = Trajectory();
  QueryOptions options;
  options.include_floor = false;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(world.Distance(samples[i++ % samples.size()], options));
  }
}
BENCHMARK(BM_DistanceOctomap)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sortie::world
