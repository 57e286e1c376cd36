// The physics settings' accuracy test (issue 22). The reference trial is the shipped pick_place
// mission on the shipped warehouse world with its realistic plant, seed 1, no faults: take-off,
// transit to the table, marker search and the approach to the first package, until the first
// grasp (17.3 s; 24.7 s before the trackers resolved the camera's mirror poses over frames,
// hw/tracker.h: the servo's goal no longer jumps, and the first poke lands sooner). It is flown
// with the default SimulationConfig (1 ms step, 20 solver iterations) and with a converged solver
// (40 iterations), and the two are compared within the tolerances stated here and in
// docs/performance.md, at every mission tick (50 Hz):
//   vehicle position (truth): kPositionTolerance;   arm joint angles (truth): kJointTolerance;
//   the gripper tip from the joints (ArmForwardKinematics): kEffectorTolerance.
// Why only until the first grasp: the closed loop with sensor noise makes threshold decisions
// (the magnet attaches or not, a pick is retried, a marker is re-detected) and is chaotic beyond
// them. Measured on this trial: a relative perturbation of 1e-15 per step (body damping 1e-12 /s)
// keeps the vehicle within 2.5 um until the grasp, then shifts a later pickup by 1.2 s and a
// package's final position by 4 cm; with 40 iterations the arm differs by 2.9 mrad (1.5 mm at the
// gripper) and the first grasp misses, succeeding on a retry at 102.9 s. Pick times, final poses
// and outcomes are therefore compared over campaigns (docs/performance.md's 20-trial before and
// after), not per trial. The step size is not varied here: docs/performance.md gives what 2 ms
// and 0.5 ms steps do to the same trial.
// The same settings twice give the same trial bit for bit (the determinism half).
// Analytic free flight (SimulationConfig::free_flight, world/free_flight.h) is held to the same
// tolerances against the converged solver, and is deterministic the same way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>
#include <vector>

#include "app/cli/run_support.h"
#include "app/trials/trial_runner.h"
#include "controllers/arm_controller.h"

namespace sortie::app {
namespace {

constexpr double kPositionTolerance = 1e-3;  // m, vehicle (measured: 0.17 mm)
// The arm is velocity-commanded by the Cartesian controller (§6.5.3.1): the solver's residual
// joint error is integrated until that loop closes it on the end effector, and the loop may trade
// shoulder against elbow, so the effector is the stated quantity and each joint gets a looser
// bound.
constexpr double kJointTolerance = 20e-3;    // rad, each joint (measured: 11.2 mrad)
constexpr double kEffectorTolerance = 5e-3;  // m, gripper tip in the body frame (measured: 2.7 mm)
constexpr double kFlightLimit = 30.0;        // s of simulated time flown (the grasp is at 17.3 s)
constexpr double kApproachAtLeast = 15.0;    // s: the compared segment reaches the grasp

// What one trial did until kFlightLimit, as compared here.
struct Flown {
  std::vector<double> tick_time;         // s
  std::vector<Eigen::Vector3d> vehicle;  // m, truth
  std::vector<Eigen::Vector2d> joints;   // rad, shoulder and elbow, truth
  std::optional<double> grasp_time;      // s, first tick with a package attached
  std::int64_t steps = 0;                // physics steps until the grasp (or the end)
  std::int64_t free_flight_steps = 0;    // of which flown analytically
};

class Recorder final : public TrialWatcher {
 public:
  explicit Recorder(Flown* flown) : flown_(flown) {}
  void Attach(dsl::Engine&) override {}
  void OnTick(const TrialTick& tick) override {
    if (flown_->grasp_time) return;
    const world::Simulation& sim = tick.hardware.simulation();
    const world::ArmState arm = sim.JointState();
    flown_->tick_time.push_back(tick.time);
    flown_->vehicle.push_back(sim.QuadrotorState().pose.translation());
    flown_->joints.push_back({arm.shoulder, arm.elbow});
    flown_->steps = sim.step_count();
    flown_->free_flight_steps = sim.free_flight_steps();
    if (sim.Gripper().attached_package) flown_->grasp_time = tick.time;
  }

 private:
  Flown* flown_;
};

Flown Fly(const world::SimulationConfig& physics) {
  LoadedRun run;
  std::ostringstream err;
  const bool ok =
      LoadRun(std::string(SORTIE_SOURCE_DIR) + "/missions/pick_place.mission", "", "", err, &run);
  EXPECT_TRUE(ok) << err.str();
  Flown flown;
  if (!ok) return flown;
  TrialSetup setup;
  setup.model = &*run.check.result.model;
  setup.vocabulary = &*run.check.vocabulary;
  setup.world = run.world;
  setup.octree = run.octree;
  std::string script_error;
  setup.operator_script = UnattendedOperatorScript(*setup.model, "", &script_error).value();
  setup.hardware.simulation = physics;
  setup.max_sim_time = kFlightLimit;
  Recorder recorder(&flown);
  setup.watcher = &recorder;
  RunTrial(setup, 1);
  return flown;
}

// Linear interpolation of a recorded series at time t (the ticks of two runs need not coincide).
template <typename Vector>
Vector At(const Flown& flown, const std::vector<Vector>& series, double t) {
  const auto it = std::lower_bound(flown.tick_time.begin(), flown.tick_time.end(), t);
  if (it == flown.tick_time.begin()) return series.front();
  if (it == flown.tick_time.end()) return series.back();
  const std::size_t i = static_cast<std::size_t>(it - flown.tick_time.begin());
  const double t0 = flown.tick_time[i - 1], t1 = flown.tick_time[i];
  const double s = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0;
  return (1.0 - s) * series[i - 1] + s * series[i];
}

// The end of the compared segment: the first grasp, or the end of the flight without one.
double SegmentEnd(const Flown& flown) {
  return flown.grasp_time.value_or(flown.tick_time.empty() ? 0.0 : flown.tick_time.back());
}

// The worst deviation of `flown` from `reference` at the reference's ticks until `until`.
struct Deviation {
  double position = 0.0;  // m, vehicle
  double joint = 0.0;     // rad, either joint
  double effector = 0.0;  // m, gripper tip in the body frame
};

Deviation Compare(const Flown& reference, const Flown& flown, double until) {
  const controllers::ArmGeometry arm;
  Deviation worst;
  for (std::size_t i = 0; i < reference.tick_time.size() && reference.tick_time[i] <= until; ++i) {
    const double t = reference.tick_time[i];
    worst.position =
        std::max(worst.position, (At(flown, flown.vehicle, t) - reference.vehicle[i]).norm());
    worst.joint = std::max(
        worst.joint, (At(flown, flown.joints, t) - reference.joints[i]).cwiseAbs().maxCoeff());
    worst.effector = std::max(worst.effector,
                              (controllers::ArmForwardKinematics(arm, At(flown, flown.joints, t)) -
                               controllers::ArmForwardKinematics(arm, reference.joints[i]))
                                  .norm());
  }
  return worst;
}

TEST(PhysicsAccuracy, DefaultSolverIterationsFlyTheReferenceApproachAsAConvergedSolverDoes) {
  world::SimulationConfig converged;
  converged.solver_iterations = 40;
  converged.free_flight = false;
  world::SimulationConfig defaults;
  defaults.free_flight = false;  // Bullet every step: the solver's own accuracy
  ASSERT_EQ(defaults.time_step, converged.time_step);
  ASSERT_LT(defaults.solver_iterations, converged.solver_iterations);
  const Flown reference = Fly(converged);
  const Flown flown = Fly(defaults);
  ASSERT_FALSE(reference.tick_time.empty());
  ASSERT_FALSE(flown.tick_time.empty());
  // Take-off, transit to the table, the marker search and the approach to the first package.
  const double until = std::min(SegmentEnd(reference), SegmentEnd(flown));
  EXPECT_GE(until, kApproachAtLeast);

  const Deviation deviation = Compare(reference, flown, until);
  RecordProperty("compared_until_s", std::to_string(until));
  RecordProperty("vehicle_error_m", std::to_string(deviation.position));
  RecordProperty("joint_error_rad", std::to_string(deviation.joint));
  RecordProperty("effector_error_m", std::to_string(deviation.effector));
  RecordProperty("first_grasp_s", flown.grasp_time ? std::to_string(*flown.grasp_time) : "none");
  RecordProperty("first_grasp_converged_s",
                 reference.grasp_time ? std::to_string(*reference.grasp_time) : "none");
  EXPECT_LE(deviation.position, kPositionTolerance);
  EXPECT_LE(deviation.joint, kJointTolerance);
  EXPECT_LE(deviation.effector, kEffectorTolerance);
}

TEST(PhysicsAccuracy, FreeFlightFliesTheReferenceApproachAsAConvergedSolverDoes) {
  world::SimulationConfig converged;
  converged.solver_iterations = 40;
  converged.free_flight = false;
  world::SimulationConfig free_flight;
  free_flight.free_flight = true;
  world::SimulationConfig bullet;
  bullet.free_flight = false;
  const Flown reference = Fly(converged);
  const Flown flown = Fly(free_flight);
  const Flown default_bullet = Fly(bullet);
  ASSERT_FALSE(reference.tick_time.empty());
  ASSERT_FALSE(flown.tick_time.empty());
  ASSERT_FALSE(default_bullet.tick_time.empty());
  const double until = std::min(SegmentEnd(reference), SegmentEnd(flown));
  EXPECT_GE(until, kApproachAtLeast);
  const Deviation deviation = Compare(reference, flown, until);
  const Deviation from_default =
      Compare(default_bullet, flown, std::min(until, SegmentEnd(default_bullet)));
  const double fraction =
      static_cast<double>(flown.free_flight_steps) / static_cast<double>(flown.steps);
  RecordProperty("compared_until_s", std::to_string(until));
  RecordProperty("vehicle_error_m", std::to_string(deviation.position));
  RecordProperty("joint_error_rad", std::to_string(deviation.joint));
  RecordProperty("effector_error_m", std::to_string(deviation.effector));
  RecordProperty("vehicle_error_vs_default_m", std::to_string(from_default.position));
  RecordProperty("joint_error_vs_default_rad", std::to_string(from_default.joint));
  RecordProperty("effector_error_vs_default_m", std::to_string(from_default.effector));
  RecordProperty("free_flight_fraction", std::to_string(fraction));
  RecordProperty("first_grasp_s", flown.grasp_time ? std::to_string(*flown.grasp_time) : "none");
  EXPECT_LE(deviation.position, kPositionTolerance);
  EXPECT_LE(deviation.joint, kJointTolerance);
  EXPECT_LE(deviation.effector, kEffectorTolerance);
  // Take-off and transit are in the open and flown analytically; the last metres to the package,
  // within the margin of the table, by Bullet. Measured 0.44 of the steps until the grasp at
  // 17.3 s (0.5-0.6 when the grasp came at 24.7 s, after a longer hover in the open).
  EXPECT_GT(fraction, 0.35);
}

TEST(PhysicsAccuracy, FreeFlightTwiceFliesTheSameTrialBitForBit) {
  world::SimulationConfig free_flight;
  free_flight.free_flight = true;
  const Flown a = Fly(free_flight);
  const Flown b = Fly(free_flight);
  ASSERT_FALSE(a.vehicle.empty());
  EXPECT_GT(a.free_flight_steps, 0);
  EXPECT_EQ(a.free_flight_steps, b.free_flight_steps);
  EXPECT_EQ(a.tick_time, b.tick_time);
  EXPECT_EQ(a.vehicle, b.vehicle);
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.grasp_time, b.grasp_time);
}

TEST(PhysicsAccuracy, TheSameSettingsTwiceFlyTheSameTrialBitForBit) {
  const Flown a = Fly({});
  const Flown b = Fly({});
  ASSERT_FALSE(a.vehicle.empty());
  EXPECT_EQ(a.tick_time, b.tick_time);
  EXPECT_EQ(a.vehicle, b.vehicle);
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.grasp_time, b.grasp_time);
}

}  // namespace
}  // namespace sortie::app
