// SimHardware: the simulated robot — the Bullet world simulation and every simulated driver over
// it, stepped together deterministically from one trial seed, with the trial's injected faults.
// A mission talks to it only through the hw/ interfaces (autopilot(), arm(), gripper(),
// motion_capture(), tracker()), exactly as it would to the real drivers.
//
// Determinism: each driver and each fault draws from its own std::mt19937_64 stream, seeded from
// the trial seed and the stream's name (random_stream.h), so adding a driver or a fault does not
// change the numbers the others see; the same world, config, seed, scenario and sequence of
// commands give the same StateHash() bit for bit.
//
// Step order (one world step of SimulationConfig::time_step, 1 ms): fault edges due now are
// applied; drivers compute their actuation (autopilot wrench, servo rates, magnets, wind and
// turbulence); the world steps; drivers sample (IMU, battery, motion capture at 100 Hz, camera
// at 30 Hz), gripper attach/release events arm the event-triggered faults, and each active
// fault's effect is checked (FaultRecord::took_effect).
//
// The plant (world.plant, world/plant.h) configures the drivers at construction: motion-capture
// latency, jitter and dropouts; the autopilot's attitude bias (drawn from the seed), motor lag and
// battery load sag; the pinhole camera and its latency; Dryden turbulence; and the packages'
// initial poses, drawn per seed within the declared ranges. Aerodynamics and the magnet act in
// world::Simulation.
//
// Faults act only on the plant and the sensors (fault_scenario.h). Controller failure
// (Table 6.4) degrades a motor, limits the actuators or biases the attitude commands; the
// controllers' status monitors must notice what follows. Nothing here sets a controller status.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "hw/sim/dryden_turbulence.h"
#include "hw/sim/fault_injector.h"
#include "hw/sim/fault_scenario.h"
#include "hw/sim/sim_arm.h"
#include "hw/sim/sim_autopilot.h"
#include "hw/sim/sim_gripper.h"
#include "hw/sim/sim_motion_capture.h"
#include "hw/sim/sim_tracker.h"
#include "hw/sim/wind_gust_model.h"
#include "world/simulation.h"
#include "world/world_file.h"

namespace sortie::hw::sim {

struct SimHardwareConfig {
  world::SimulationConfig simulation;
  SimAutopilotConfig autopilot;
  SimArmConfig arm;
  MotionCaptureConfig motion_capture;
  SimTrackerConfig tracker;
  // Joint angles at the start; the arm's folded pose when unset.
  std::optional<JointVector> initial_joints;
};

// Throws FaultScenarioError (file, line, key) when `scenario` asks for something `world` cannot
// produce: a marker or object it does not have, a gripper or object fault without packages.
void CheckFaultsProducible(const FaultScenario& scenario, const world::WorldDescription& world);

class SimHardware {
 public:
  // Runs CheckFaultsProducible first: a refused scenario throws before anything is built.
  SimHardware(world::WorldDescription world, std::uint64_t trial_seed,
              SimHardwareConfig config = {}, const FaultScenario& faults = {});
  SimHardware(const SimHardware&) = delete;
  SimHardware& operator=(const SimHardware&) = delete;

  void Step();
  // Steps until `seconds` more sim time have passed (whole steps).
  void Advance(double seconds);
  double time() const { return simulation_->time(); }
  std::uint64_t trial_seed() const { return trial_seed_; }

  Autopilot& autopilot() { return *autopilot_; }
  Arm& arm() { return *arm_; }
  Gripper& gripper() { return *gripper_; }
  PoseSource& motion_capture() { return *motion_capture_; }
  Tracker& tracker() { return *tracker_; }

  // The concrete drivers and the world, for tests, the trial database and the app's truth.
  SimAutopilot& sim_autopilot() { return *autopilot_; }
  SimTracker& sim_tracker() { return *tracker_; }
  SimMotionCapture& sim_motion_capture() { return *motion_capture_; }
  world::Simulation& simulation() { return *simulation_; }
  const world::Simulation& simulation() const { return *simulation_; }

  // The gust fault's force now (W, N), the turbulence wind now (W, m/s), and the log of every
  // fault that started or ended, with what the simulator did and whether it took effect.
  Eigen::Vector3d WindForce() const;
  Eigen::Vector3d TurbulenceVelocity() const;
  const FaultInjector& faults() const { return injector_; }
  // The world as built: the packages at their seeded initial poses.
  const world::WorldDescription& world() const { return world_; }

  // The world's state hash combined with every driver's reported state.
  std::uint64_t StateHash() const;

 private:
  void ApplyFaultEdges(double now);
  void ApplyFaultLevels(double dt);
  void CheckFaultEffects();
  void KickReleasedPackage(const FaultEdge& edge);
  void KnockPackage(const FaultEdge& edge);
  void WatchDisplacement(std::size_t fault_index, int package);

  world::WorldDescription world_;
  std::uint64_t trial_seed_;
  std::unique_ptr<world::Simulation> simulation_;
  std::unique_ptr<SimAutopilot> autopilot_;
  std::unique_ptr<SimArm> arm_;
  std::unique_ptr<SimGripper> gripper_;
  std::unique_ptr<SimMotionCapture> motion_capture_;
  std::unique_ptr<SimTracker> tracker_;
  FaultInjector injector_;
  std::optional<WindGustModel> wind_;
  std::optional<DrydenTurbulence> turbulence_;
  std::optional<int> last_released_package_;
  bool confusion_active_ = false;
  std::optional<std::size_t> weak_magnet_fault_;  // gripper_fails_to_hold acting now
  struct DisplacementWatch {
    std::size_t fault_index;
    int package;
    Eigen::Vector3d start;
    double check_at_s;
  };
  std::vector<DisplacementWatch> watches_;
  std::uint64_t mocap_faulted_ = 0, camera_suppressed_ = 0, hidden_ = 0, confused_ = 0;
};

}  // namespace sortie::hw::sim
