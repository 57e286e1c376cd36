// Physics and collision benchmarks of world/: ns per physics step of the warehouse scene
// (quadrotor + arm + four packages, the vehicle flying level; real-time factor as a counter), and
// clearance of a 100-sample trajectory against the primitive world and against a ~100k-voxel
// OctoMap.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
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

// The flying vehicle's wrench for one step: thrust equal to the robot's weight and a PD torque
// holding the body level (20 rad/s, critically damped), as tests/peer/mujoco's LevellingTorque,
// so that the benchmark measures a vehicle in flight (without it the body tipped over and fell
// within the first seconds, and the benchmark measured a robot lying on the floor).
void StepLevelled(Simulation& sim, const WorldDescription& world) {
  const BodyState state = sim.QuadrotorState();
  const Eigen::Matrix3d rotation = state.pose.linear();
  const double inertia = world.robot.body_inertia_diagonal.x();
  const double frequency = 20.0;  // rad/s
  const Eigen::Vector3d tilt = rotation.col(2).cross(Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d torque =
      inertia * (frequency * frequency * tilt - 2.0 * frequency * state.angular_velocity);
  sim.SetRotorWrench(sim.RobotMass() * world.gravity, rotation.transpose() * torque);
  sim.Step();
}

// Checked at the end: the benchmark measured a vehicle in the air, upright, near its start.
void CheckFlying(benchmark::State& state, const Simulation& sim) {
  const BodyState body = sim.QuadrotorState();
  const Eigen::Vector3d offset = body.pose.translation() - Eigen::Vector3d(-1.0, 0.0, 1.2);
  // The arm's weight off the thrust axis tilts the levelled body a little: it drifts up to ~1 m
  // between two teleports, never down to the floor.
  // (measured 0.98 m up in BM_WarehouseStepNoSleeping): in the air is above 0.5 m, within 2 m.
  if (offset.norm() > 2.0 || body.pose.translation().z() < 0.5 || body.pose.linear()(2, 2) < 0.95 ||
      sim.Crash().crashed) {
    state.SkipWithError(("the vehicle did not stay in the air near its start: at (" +
                         std::to_string(body.pose.translation().x()) + ", " +
                         std::to_string(body.pose.translation().y()) + ", " +
                         std::to_string(body.pose.translation().z()) + ") m, crash " +
                         std::to_string(sim.Crash().crashed))
                            .c_str());
  }
  state.counters["height_m"] = body.pose.translation().z();
}

// The vehicle at rest at the benchmarks' start, where each is teleported back every 4 s. (A
// BodyState's velocities are zero by default; `{pose, {}, {}}` would leave them uninitialised, as
// `{}` does not zero an Eigen vector.)
BodyState AtRestAtStart() {
  BodyState start;
  start.pose = MakePose({-1.0, 0.0, 1.2});
  return start;
}

// Hovering under the levelling wrench with the arm moving (shoulder 0.3 <-> 0.5 rad every 2 s),
// teleported back to its start every 4 s: the robot's bodies are active, the packages rest on
// the table (asleep after two seconds, as in a real trial).
void BM_WarehouseStep(benchmark::State& state) {
  WorldDescription world = Warehouse();
  world.start_pose = MakePose({-1.0, 0.0, 1.2});
  SimulationConfig bullet;
  bullet.free_flight = false;  // Bullet every step
  Simulation sim(world, bullet, 0.3, 0.2);
  int step = 0;
  for (auto _ : state) {
    if (step % 2000 == 0) sim.SetJointTargets(0.3 + 0.2 * ((step / 2000) % 2), 0.2);
    StepLevelled(sim, world);
    ++step;
    if (step % 4000 == 0) sim.SetQuadrotorState(AtRestAtStart());
  }
  CheckFlying(state, sim);
  state.counters["real_time_factor"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sim.time_step(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WarehouseStep);

// The same with analytic free flight (SimulationConfig::free_flight): the vehicle is far from
// every other body, so every step is flown analytically (free_flight counter: the fraction).
void BM_WarehouseStepFreeFlight(benchmark::State& state) {
  WorldDescription world = Warehouse();
  world.start_pose = MakePose({-1.0, 0.0, 1.2});
  SimulationConfig config;
  config.free_flight = true;
  Simulation sim(world, config, 0.3, 0.2);
  int step = 0;
  const BodyState start = AtRestAtStart();
  for (auto _ : state) {
    if (step % 2000 == 0) sim.SetJointTargets(0.3 + 0.2 * ((step / 2000) % 2), 0.2);
    StepLevelled(sim, world);
    ++step;
    if (step % 4000 == 0) sim.SetQuadrotorState(start);
  }
  CheckFlying(state, sim);
  state.counters["real_time_factor"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sim.time_step(), benchmark::Counter::kIsRate);
  state.counters["free_flight"] =
      static_cast<double>(sim.free_flight_steps()) / static_cast<double>(sim.step_count());
}
BENCHMARK(BM_WarehouseStepFreeFlight);

// The same with every package awake (sleeping disabled): the worst case.
// The ground effect's height (Simulation::HeightOverSurface, every step of a trial with the
// realistic plant): analytic (0) or by Bullet's ray test (1), from seeded points over the room
// at the heights the vehicle flies, 8 rotor radii of range.
void BM_HeightOverSurface(benchmark::State& state) {
  const WorldDescription world = Warehouse();
  const Simulation sim(world);
  std::vector<Eigen::Vector3d> points;
  std::uint64_t seed = 22;
  const auto unit = [&seed] {  // a fixed LCG: the same points every run
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) * 0x1.0p-53;
  };
  for (int i = 0; i < 1024; ++i) {
    points.emplace_back(-2.8 + 5.6 * unit(), -2.8 + 5.6 * unit(), 0.2 + 1.8 * unit());
  }
  const bool by_ray = state.range(0) != 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& point = points[i++ % points.size()];
    const double height =
        by_ray ? sim.HeightOverSurfaceByRay(point, 0.8) : sim.HeightOverSurface(point, 0.8).height;
    benchmark::DoNotOptimize(height);
  }
}
BENCHMARK(BM_HeightOverSurface)->ArgName("by_ray")->Arg(0)->Arg(1);

// The camera's line of sight (issue 22), per segment: camera -> marker segments from 256 seeded
// flight positions (yaw and height varied) to every marker of the world, decided analytically
// (world/ray_cast.h, by_ray 0) or by Bullet's ray test (by_ray 1); world 0 the warehouse, 1 the
// cluttered world with its OctoMap. The counters are the share of blocked segments and of the
// analytic decisions that fell back to the ray.
void BM_LineOfSight(benchmark::State& state) {
  const bool by_ray = state.range(0) != 0;
  const WorldDescription world = LoadWorldFile(
      std::filesystem::path(SORTIE_SOURCE_DIR) /
      (state.range(1) == 0 ? "missions/worlds/warehouse.toml" : "missions/worlds/cluttered.toml"));
  Simulation sim(world);
  std::uint64_t seed = 22;
  const auto unit = [&seed] {  // a fixed LCG: the same segments every run
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) * 0x1.0p-53;
  };
  std::vector<Eigen::Vector3d> markers;
  for (const Package& package : world.packages) {
    markers.push_back(sim.MarkerPose(package.marker_id)->translation());
  }
  for (const Slot& slot : world.slots) {
    if (slot.marker) markers.push_back(slot.marker->pose.translation());
  }
  for (const Marker& marker : world.markers) markers.push_back(marker.pose.translation());
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments;
  for (int i = 0; i < 256; ++i) {
    const Eigen::Vector3d camera(-2.4 + 3.8 * unit(), -2.4 + 4.8 * unit(), 0.5 + 1.7 * unit());
    for (const Eigen::Vector3d& marker : markers) segments.emplace_back(camera, marker);
  }
  std::size_t i = 0;
  std::int64_t blocked = 0;
  for (auto _ : state) {
    const auto& [from, to] = segments[i++ % segments.size()];
    const bool clear = by_ray ? sim.LineOfSightByRay(from, to) : sim.LineOfSight(from, to);
    blocked += clear ? 0 : 1;
    benchmark::DoNotOptimize(clear);
  }
  const LineOfSightCounts counts = sim.line_of_sight_counts();
  state.counters["blocked"] = static_cast<double>(blocked) / static_cast<double>(i);
  if (!by_ray) {
    state.counters["fell_back"] =
        static_cast<double>(counts.by_ray) / static_cast<double>(counts.analytic + counts.by_ray);
  }
}
BENCHMARK(BM_LineOfSight)->ArgNames({"by_ray", "world"})->ArgsProduct({{0, 1}, {0, 1}});

// The autopilot's landing ray (hw/sim/sim_autopilot.cc): Bullet's RayCast 3 m straight down from
// 1024 seeded positions over the warehouse, per ray.
void BM_LandingRay(benchmark::State& state) {
  const WorldDescription world = Warehouse();
  const Simulation sim(world);
  std::uint64_t seed = 22;
  const auto unit = [&seed] {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) * 0x1.0p-53;
  };
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 1024; ++i) {
    points.emplace_back(-2.8 + 5.6 * unit(), -2.8 + 5.6 * unit(), 0.2 + 1.8 * unit());
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& point = points[i++ % points.size()];
    benchmark::DoNotOptimize(sim.RayCast(point, point - Eigen::Vector3d(0.0, 0.0, 3.0)));
  }
}
BENCHMARK(BM_LandingRay);

void BM_WarehouseStepNoSleeping(benchmark::State& state) {
  WorldDescription world = Warehouse();
  world.start_pose = MakePose({-1.0, 0.0, 1.2});
  SimulationConfig config;
  config.enable_sleeping = false;
  config.free_flight = false;
  Simulation sim(world, config, 0.3, 0.2);
  int step = 0;
  for (auto _ : state) {
    if (step % 2000 == 0) sim.SetJointTargets(0.3 + 0.2 * ((step / 2000) % 2), 0.2);
    StepLevelled(sim, world);
    if (++step % 4000 == 0) sim.SetQuadrotorState(AtRestAtStart());
  }
  CheckFlying(state, sim);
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
