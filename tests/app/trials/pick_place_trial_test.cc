// End-to-end trials of the shipped pick-and-place mission on the shipped warehouse world: the
// real checker, interpreter, behaviour library, robot system, simulated drivers and Bullet world.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/cli/run_support.h"
#include "app/trials/trial_runner.h"
#include "dsl/event_script.h"
#include "hw/sim/fault_scenario.h"

namespace sortie::app {
namespace {

const std::string kMissions = std::string(SORTIE_SOURCE_DIR) + "/missions/";

struct Loaded {
  LoadedRun run;
  TrialSetup setup;
};

std::unique_ptr<Loaded> Load(const std::string& faults = "") {
  auto loaded = std::make_unique<Loaded>();
  std::ostringstream err;
  const bool ok = LoadRun(kMissions + "pick_place.mission", "",
                          faults.empty() ? "" : kMissions + "faults/" + faults, err, &loaded->run);
  EXPECT_TRUE(ok) << err.str();
  if (!ok) return nullptr;
  TrialSetup& setup = loaded->setup;
  setup.model = &*loaded->run.check.result.model;
  setup.vocabulary = &*loaded->run.check.vocabulary;
  setup.world = loaded->run.world;
  setup.octree = loaded->run.octree;
  setup.faults = loaded->run.faults;
  std::string script_error;  // the mission's own operator section
  setup.operator_script = UnattendedOperatorScript(*setup.model, "", &script_error).value();
  setup.max_sim_time = 600.0;
  return loaded;
}

std::string Summary(const TrialResult& result) {
  std::ostringstream out;
  out << "outcome " << (result.outcome == TrialOutcome::kSuccess ? "success" : "failure") << " "
      << result.failure_mode << " (" << result.failure_detail << "), placed "
      << result.packages_placed << "/" << result.packages_total << ", sim " << result.sim_time
      << " s\n";
  for (const auto& record : result.trace) {
    if (record.kind == dsl::TraceRecord::Kind::kFired ||
        record.kind == dsl::TraceRecord::Kind::kRejected ||
        record.kind == dsl::TraceRecord::Kind::kNote) {
      out << "  " << record.time << " " << record.from << " " << record.event << " " << record.to
          << " " << record.reason << record.detail << "\n";
    }
  }
  return out.str();
}

// The seed of the fault-free trial and of the fault trials that need its first picks.
constexpr std::uint64_t kPickSeed = 1;

TEST(PickPlaceTrial, FaultFreeTrialPlacesEveryPackageInItsOwnSlot) {
  auto loaded = Load();
  ASSERT_TRUE(loaded);
  // Seed 2, not kPickSeed: seed 1's course beyond the first grasp is chaotic (docs/
  // performance.md). Measured: with Bullet every step it placed all four (253 s with the
  // ground-effect ray, 333 s with the analytic height, which differs from the ray by < 1e-6 m),
  // and with analytic free flight (the default) and the ray too (265 s); with free flight and
  // the analytic height package 3 pulls off the magnet at 71.7 s during a lift (a Bullet-flown
  // carry) and the trial fails as gripper_failed_to_hold. Seed 2 places all four (269 s).
  const TrialResult result = RunTrial(loaded->setup, 2);
  EXPECT_EQ(result.outcome, TrialOutcome::kSuccess) << Summary(result);
  EXPECT_EQ(result.packages_placed, result.packages_total);
  ASSERT_EQ(result.picks.size(), loaded->setup.world.packages.size());
  for (const PickRecord& pick : result.picks) {
    EXPECT_TRUE(pick.success) << pick.object_marker;
    ASSERT_TRUE(pick.pick_time.has_value());
    EXPECT_GT(*pick.pick_time, 0.0);
  }
  ASSERT_TRUE(result.tracking.has_value());
  EXPECT_LT(result.tracking->mae_x, 0.05);
  EXPECT_LT(result.tracking->mae_z, 0.05);
}

// --- The MPC tracker (§6.3.2) in the loop.

TEST(PickPlaceTrial, MpcTrackerPlacesEveryPackageInItsOwnSlot) {
  auto loaded = Load();
  ASSERT_TRUE(loaded);
  loaded->setup.robot.tracking_controller = TrackingController::kMpc;
  const TrialResult result = RunTrial(loaded->setup, 1);
  EXPECT_EQ(result.outcome, TrialOutcome::kSuccess) << Summary(result);
  EXPECT_EQ(result.packages_placed, result.packages_total);
  for (const PickRecord& pick : result.picks) EXPECT_TRUE(pick.success) << pick.object_marker;
  // Every trajectory period was the MPC's, one solve per 100 Hz period (h = 0.01 s, §6.3.2).
  EXPECT_EQ(result.trackers.acceleration_periods, 0);
  EXPECT_GT(result.trackers.mpc_solves, 1000);
  EXPECT_EQ(result.trackers.mpc_failed_solves, 0);  // no solve diverged in a fault-free flight
  EXPECT_EQ(result.trackers.mpc_periods, result.trackers.mpc_solves);
  // Stagewise Newton to the convergence test within the budget: at least 95 % of the solves.
  EXPECT_GE(static_cast<double>(result.trackers.mpc_converged_solves),
            0.95 * static_cast<double>(result.trackers.mpc_solves))
      << result.trackers.mpc_converged_solves << " of " << result.trackers.mpc_solves;
  ASSERT_TRUE(result.tracking.has_value());
  EXPECT_LT(result.tracking->mae_x, 0.03);
  EXPECT_LT(result.tracking->mae_y, 0.03);
  EXPECT_LT(result.tracking->mae_z, 0.03);
  EXPECT_LT(result.tracking->mae_yaw, 0.02);
}

TEST(PickPlaceTrial, AMissionSelectsTheMpcAndReadsItsSolverStatus) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "sortie_use_controller";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "pick_place_mpc.mission").string();
  std::ofstream(path) << "mission pick_place_mpc\nrobot uav_arm\nworld \"" << kMissions
                      << "worlds/warehouse.toml\"\ntick 50 Hz\nimport \"" << kMissions
                      << "pick_place.mission\"\ninitial Landed\n"
                      << "extend state TakingOff {\n  entry use_controller(\"mpc\")\n}\n"
                      // The solves converge within their budget: the mission reads that (and
                      // gives up, as it would on "diverged", to show the guard fired).
                      << "extend state WaitingForPackage {\n"
                      << "  while mpc_solver(\"converged\", for: 0.2 s) => NoneLeft\n}\n";
  LoadedRun run;
  std::ostringstream err;
  ASSERT_TRUE(LoadRun(path, "", "", err, &run)) << err.str();
  TrialSetup setup;
  setup.model = &*run.check.result.model;
  setup.vocabulary = &*run.check.vocabulary;
  setup.world = run.world;
  setup.octree = run.octree;
  std::string script_error;  // the mission's own operator section
  setup.operator_script = UnattendedOperatorScript(*setup.model, "", &script_error).value();
  setup.max_sim_time = 60.0;
  const TrialResult result = RunTrial(setup, 1);
  EXPECT_EQ(result.trackers.acceleration_periods, 0) << Summary(result);
  EXPECT_GE(result.trackers.mpc_solves, 10) << Summary(result);
  EXPECT_TRUE(std::any_of(result.trace.begin(), result.trace.end(), [](const auto& record) {
    return record.kind == dsl::TraceRecord::Kind::kInternalAction && record.event == "NoneLeft" &&
           record.from == "WaitingForPackage";
  })) << Summary(result);
  EXPECT_TRUE(std::any_of(result.trace.begin(), result.trace.end(), [](const auto& record) {
    return record.kind == dsl::TraceRecord::Kind::kNote && record.event == "use_controller" &&
           record.detail == "mpc";
  })) << Summary(result);
}

// The aerial-manipulator model (5.2)-(5.8) chosen by the mission: it flies the whole trial.
TEST(PickPlaceTrial, AMissionSelectsTheAerialManipulatorMpcAndItPlacesThePackages) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "sortie_use_controller_manipulator";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "pick_place_mpc_manipulator.mission").string();
  std::ofstream(path)
      << "mission pick_place_mpc_manipulator\nrobot uav_arm\nworld \"" << kMissions
      << "worlds/warehouse.toml\"\ntick 50 Hz\nimport \"" << kMissions
      << "pick_place.mission\"\ninitial Landed\n"
      << "extend state TakingOff {\n  entry use_controller(\"mpc_manipulator\")\n}\n";
  LoadedRun run;
  std::ostringstream err;
  ASSERT_TRUE(LoadRun(path, "", "", err, &run)) << err.str();
  TrialSetup setup;
  setup.model = &*run.check.result.model;
  setup.vocabulary = &*run.check.vocabulary;
  setup.world = run.world;
  setup.octree = run.octree;
  std::string script_error;
  setup.operator_script = UnattendedOperatorScript(*setup.model, "", &script_error).value();
  setup.max_sim_time = 120.0;  // the first packages
  const TrialResult result = RunTrial(setup, 1);
  EXPECT_EQ(result.trackers.acceleration_periods, 0) << Summary(result);
  EXPECT_GT(result.trackers.mpc_solves, 1000) << Summary(result);
  EXPECT_EQ(result.trackers.mpc_failed_solves, 0) << Summary(result);
  // Below the quadrotor model's fraction (100 %): while the arm moves, the plan sits on the rate
  // clamp (5.7), where the problem is non-smooth, and those solves spend the budget. So the
  // fraction follows how much of the window the arm moves in. Measured in the first 120 s of
  // seed 1: 11,053 of 11,876 (93.1 %) with the Gauss-Newton camera pose, 88.7 % of 10,539 with
  // the IPPE pose (the trial reaches its first grasp, and so arm motion, at another time). The
  // physics' integrator does not move it: 10,536 of 11,876 with analytic free flight (the
  // default), 10,537 with Bullet at 40 iterations, 10,539 with Bullet at 20 (docs/
  // performance.md). The bound is 85 %: below it the manipulator MPC is failing outside the arm's
  // motion.
  EXPECT_GE(static_cast<double>(result.trackers.mpc_converged_solves),
            0.85 * static_cast<double>(result.trackers.mpc_solves))
      << result.trackers.mpc_converged_solves << " of " << result.trackers.mpc_solves;
  EXPECT_GE(result.packages_placed, 1) << Summary(result);
  ASSERT_TRUE(result.tracking.has_value());
  EXPECT_LT(result.tracking->mae_x, 0.03);
  EXPECT_LT(result.tracking->mae_y, 0.03);
  EXPECT_LT(result.tracking->mae_z, 0.03);
  EXPECT_TRUE(std::any_of(result.trace.begin(), result.trace.end(), [](const auto& record) {
    return record.kind == dsl::TraceRecord::Kind::kNote && record.event == "use_controller" &&
           record.detail == "mpc_manipulator";
  })) << Summary(result);
}

// --- Faults (Table 6.4), manual override, low battery, determinism.
// -------------------------------

// Each fault trial is bounded: a few packages at ~45 s each, then hovering or landing.
constexpr double kFaultTrialTime = 400.0;

std::unique_ptr<Loaded> LoadWithScenario(const std::string& scenario_text) {
  auto loaded = Load();
  if (!loaded) return nullptr;
  loaded->setup.faults = hw::sim::ParseFaultScenario(scenario_text, "<test scenario>");
  loaded->setup.max_sim_time = kFaultTrialTime;
  return loaded;
}

std::unique_ptr<Loaded> LoadWithFile(const std::string& file) {
  auto loaded = Load(file);
  if (loaded) loaded->setup.max_sim_time = kFaultTrialTime;
  return loaded;
}

bool Injected(const TrialResult& result, std::string_view fault) {
  return std::any_of(result.faults_injected.begin(), result.faults_injected.end(),
                     [&](const InjectedFault& record) { return record.fault == fault; });
}

std::string Faults(const TrialResult& result) {
  std::string out = "final state " + result.final_state + "; faults:";
  for (const InjectedFault& f : result.faults_injected) {
    out += " [" + f.fault + ": " + f.detail +
           (f.took_effect
                ? " (took effect at " + std::to_string(f.effect_time) + " s: " + f.effect + ")"
                : " (no effect)") +
           "]";
  }
  return out + "\n" + Summary(result);
}

// The record of the package with `marker`, or null.
const PickRecord* PickOf(const TrialResult& result, int marker) {
  for (const PickRecord& pick : result.picks) {
    if (pick.object_marker == marker) return &pick;
  }
  return nullptr;
}

bool Fired(const TrialResult& result, std::string_view event) {
  return std::any_of(result.trace.begin(), result.trace.end(), [&](const dsl::TraceRecord& r) {
    return r.kind == dsl::TraceRecord::Kind::kFired && r.event == event;
  });
}

// A fault trial that ends safely with the Table 6.4 failure mode of the fault.
void ExpectSafeFailure(const TrialResult& result, std::string_view fault, std::string_view mode) {
  EXPECT_TRUE(Injected(result, fault)) << Faults(result);
  EXPECT_NE(result.failure_mode, failure_mode::kCrash) << Faults(result);
  // Hovering for the operator, in the pilot's hands, or landed (Sorted: the mission's declared
  // success state, whose `success when all_placed` the world then refutes).
  EXPECT_TRUE(result.final_state == "Hovering" || result.final_state == "Sorted" ||
              result.final_state == "ManualControl")
      << Faults(result);
  EXPECT_LT(result.sim_time, kFaultTrialTime) << "timed out: " << Faults(result);
  EXPECT_EQ(result.outcome, TrialOutcome::kFailure) << Faults(result);
  EXPECT_EQ(result.failure_mode, mode) << Faults(result);
  EXPECT_LT(result.packages_placed, result.packages_total);
  // Every pick record counted as placed rests in its slot. The converse need not hold: a package
  // dropped over its own slot can come to rest in it without a release (in the misplacing test,
  // package 3 drops while being placed beside the misplaced package 4 and lands in its slot).
  int placed_records = 0;
  for (const PickRecord& pick : result.picks) placed_records += pick.success ? 1 : 0;
  EXPECT_LE(placed_records, result.packages_placed) << Faults(result);
}

TEST(PickPlaceTrial, ObjectMisplacedOnShelfEndsSafely) {
  // The shipped file's knock (35 cm of slide) goes in a seeded direction, and for seed 1 it was
  // into the shelf's back panel: the package stops against it, 17 cm from where it was put but
  // still inside its own slot, so it is placed (a physical outcome the file's comment allows).
  // Here the knock goes sideways (-y): the package released (package 4, slot high_right at
  // y = 1.75 m) slides across the slot boundary at y = 1.5 m into high_left.
  auto loaded = LoadWithScenario(
      "[faults.object_misplaced_on_shelf]\n"
      "offset_m = 0.35\n"
      "direction = [0.0, -1.0]\n");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  ExpectSafeFailure(result, "object_misplaced_on_shelf", failure_mode::kObjectMisplaced);
  EXPECT_EQ(result.packages_placed, result.packages_total - 1) << Faults(result);
  // The one pushed (with seed 2 not the first released): released, but not placed.
  const auto pushed = std::find_if(result.picks.begin(), result.picks.end(),
                                   [](const PickRecord& p) { return !p.success; });
  ASSERT_NE(pushed, result.picks.end()) << Faults(result);
  EXPECT_TRUE(pushed->place_time.has_value());
  // The robot believes every package placed and lands in Sorted; the world says one is not in
  // its slot: `success when all_placed` fails, and the diagnosis names the cause.
  EXPECT_EQ(result.final_state, "Sorted") << Faults(result);
  EXPECT_NE(result.failure_detail.find("`success when all_placed` does not hold"),
            std::string::npos)
      << Faults(result);
}

TEST(PickPlaceTrial, DropInTransitIsRepickedAndPlaced) {
  // The shipped scenario: the first package held is dropped 1 s after the grasp.
  auto loaded = LoadWithFile("gripper_fails_to_hold.toml");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  EXPECT_TRUE(Injected(result, "gripper_fails_to_hold")) << Faults(result);
  EXPECT_TRUE(Fired(result, "Dropped")) << Faults(result);
  ASSERT_FALSE(result.picks.empty());
  const PickRecord& dropped = result.picks.front();
  EXPECT_EQ(
      std::count_if(result.picks.begin(), result.picks.end(),
                    [&](const PickRecord& p) { return p.object_marker == dropped.object_marker; }),
      1)
      << "one record per package";
  EXPECT_GT(dropped.attempts, 1) << Faults(result);
  EXPECT_TRUE(dropped.success) << Faults(result);
  EXPECT_EQ(result.outcome, TrialOutcome::kSuccess) << Faults(result);
  EXPECT_EQ(result.packages_placed, result.packages_total);
  EXPECT_EQ(result.final_state, "Sorted");
}

TEST(PickPlaceTrial, GripperFailingToHoldEveryTimeEndsSafely) {
  // Every grasp drops: the Dropped recovery's retries run out and the robot hovers.
  std::string scenario;
  // One fault per 5 s window: each arms in its window and drops the grasp made in it.
  for (int i = 0; i < 80; ++i) {
    scenario += "[[faults.gripper_fails_to_hold]]\ndelay_s = 1.0\nwindow = [" +
                std::to_string(5 * i) + ".0, " + std::to_string(5 * (i + 1)) + ".0]\n";
  }
  auto loaded = LoadWithScenario(scenario);
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  ExpectSafeFailure(result, "gripper_fails_to_hold", failure_mode::kGripperFailedToHold);
  EXPECT_EQ(result.final_state, "Hovering");
  EXPECT_EQ(result.packages_placed, 0);
}

TEST(PickPlaceTrial, MotionCaptureLostWhileGrippingAbortsToHovering) {
  auto loaded = LoadWithFile("mocap_lost_while_gripping.toml");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  ExpectSafeFailure(result, "mocap_lost_while_gripping", failure_mode::kMotionCaptureLost);
  EXPECT_EQ(result.final_state, "Hovering");
  EXPECT_TRUE(Fired(result, "Abort")) << Faults(result);
}

TEST(PickPlaceTrial, ControllerFailureAbortsToHovering) {
  auto loaded = LoadWithFile("controller_failure.toml");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, 1);
  ExpectSafeFailure(result, "controller_failure", failure_mode::kControllerFailed);
  EXPECT_EQ(result.final_state, "Hovering");
  EXPECT_TRUE(Fired(result, "Abort")) << Faults(result);
}

TEST(PickPlaceTrial, GripperSwitchFailingForGoodEndsSafely) {
  auto loaded = LoadWithFile("gripper_switch_fails_to_detect.toml");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  ExpectSafeFailure(result, "gripper_switch_fails_to_detect", failure_mode::kGripperSwitchFailed);
  EXPECT_EQ(result.final_state, "Hovering");
  EXPECT_EQ(result.packages_placed, 0);
  EXPECT_TRUE(Fired(result, "Reset")) << Faults(result);
  // Earned from the physics: the world had the plate against the face, the switch said nothing.
  EXPECT_NE(result.failure_detail.find("lay against the gripper face"), std::string::npos)
      << Faults(result);
}

// A switch stuck closed reports a plate from the start: the mission believes each package held
// half a second into its pick and carries nothing to the shelf. The world had no plate against
// the face, so the diagnosis names the switch (it was "object_misplaced": the package "released"
// in a slot yet resting on the table), and no pick counts.
TEST(PickPlaceTrial, ASwitchStuckClosedIsDiagnosedFromTheMissingPlateAndPicksNothing) {
  auto loaded = LoadWithScenario(
      "[faults.gripper_switch_fails_to_detect]\nmode = \"stuck_closed\"\nwindow = [0.0, 1000.0]\n");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  ASSERT_EQ(result.outcome, TrialOutcome::kFailure) << Faults(result);
  EXPECT_EQ(result.failure_mode, failure_mode::kGripperSwitchFailed) << result.failure_detail;
  EXPECT_NE(result.failure_detail.find("no plate lay against the gripper face"), std::string::npos)
      << result.failure_detail;
  EXPECT_EQ(result.packages_placed, 0);
  for (const PickRecord& pick : result.picks) EXPECT_FALSE(pick.pick_time) << pick.object_marker;
}

// When the first Pick state of a fault-free trial of seed `seed` starts (s), or -1.
double FirstPickStart(std::uint64_t seed) {
  auto probe = Load();
  if (!probe) return -1.0;
  probe->setup.max_sim_time = 120.0;
  const TrialResult result = RunTrial(probe->setup, seed);
  for (const auto& record : result.trace) {
    if (record.kind == dsl::TraceRecord::Kind::kFired && record.to == "Pick") return record.time;
  }
  return -1.0;
}

TEST(PickPlaceTrial, GripperSwitchFailingForOnePickIsRetriedAndSucceeds) {
  // Stuck open through the first pick's 20 s grip timeout, then well. When that pick starts
  // depends on the plant (how long the servo to the package takes), so a fault-free trial of the
  // same seed tells: up to the grip the stuck switch changes nothing the robot does.
  const double pick_start = FirstPickStart(kPickSeed);
  ASSERT_GT(pick_start, 0.0);
  auto loaded = LoadWithScenario("[faults.gripper_switch_fails_to_detect]\nwindow = [0.0, " +
                                 std::to_string(pick_start + 22.0) + "]\n");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  EXPECT_TRUE(Injected(result, "gripper_switch_fails_to_detect")) << Faults(result);
  EXPECT_TRUE(Fired(result, "Reset")) << Faults(result);
  const auto retried = std::find_if(result.picks.begin(), result.picks.end(),
                                    [](const PickRecord& p) { return p.attempts > 1; });
  ASSERT_NE(retried, result.picks.end()) << Faults(result);
  EXPECT_TRUE(retried->success) << Faults(result);
  EXPECT_EQ(result.outcome, TrialOutcome::kSuccess) << Faults(result);
  EXPECT_EQ(result.packages_placed, result.packages_total);
  EXPECT_EQ(result.final_state, "Sorted");
}

TEST(PickPlaceTrial, ObjectMovedOutOfWorkspaceEndsSafely) {
  // Knocked off the far edge of the table (+x), away from its neighbours: a seeded direction
  // along the row (seed 1 draws +y) pushes package 3 and package 4 along too, which is physics
  // but another test.
  auto loaded = LoadWithScenario(
      "[faults.object_out_of_workspace]\n"
      "window = [1.0, inf]\n"
      "object = \"package_2\"\n"
      "distance_m = 3.5\n"
      "direction = [1.0, 0.0]\n");
  ASSERT_TRUE(loaded);
  // Seed 2: with seed 1 this trial is one whose later course the integrator decides. Measured
  // (tests/app/trials/physics_accuracy_test.cc's reasoning, docs/performance.md): Bullet at 20
  // iterations placed the other three (object_out_of_workspace, 154.9 s); Bullet at 40 iterations
  // (the converged solver) and analytic free flight (the default, within 0.1 mm of it over the
  // approach) both diverge by ~0.1 mm by 51 s, where the camera's pose of marker 3 takes the
  // mirror IPPE candidate, the pick is retried, and a later grasp pulls off the magnet:
  // gripper_failed_to_hold, a safe end but another diagnosis; a 1e-15 perturbation of Bullet
  // (body damping 1e-12 /s) keeps the diagnosis but moves the end from 154.9 s to 224.2 s. Seed 2
  // picks every other package at its first attempt with each of the three.
  const TrialResult result = RunTrial(loaded->setup, 2);
  ExpectSafeFailure(result, "object_out_of_workspace", failure_mode::kObjectOutOfWorkspace);
  EXPECT_EQ(result.packages_placed, result.packages_total - 1) << Faults(result);
  EXPECT_EQ(PickOf(result, 2), nullptr) << Faults(result);
}

TEST(PickPlaceTrial, APackageMovedOffThePickAreaIsNotLookedForEvenWhenInView) {
  // Seed 1 moves package 1 onto the floor 1.9 m from the table, still in the camera's view: only
  // packages inside the world's pick_area are picked, so it is left alone.
  auto loaded = LoadWithFile("object_out_of_workspace.toml");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, 1);
  ExpectSafeFailure(result, "object_out_of_workspace", failure_mode::kObjectOutOfWorkspace);
  EXPECT_EQ(result.packages_placed, result.packages_total - 1) << Faults(result);
  EXPECT_EQ(PickOf(result, 1), nullptr) << Faults(result);
}

// A world whose package 1 sits on the crate (outside the pick area) from the start and whose
// table holds package 2 only. The world file refuses such a package ("the robot would never look
// for it"), so the test moves it in the loaded description.
std::unique_ptr<Loaded> LoadWithAPackageOnTheCrate(const std::string& scenario_text = "") {
  auto loaded = scenario_text.empty() ? Load() : LoadWithScenario(scenario_text);
  if (!loaded) return nullptr;
  world::WorldDescription& world = loaded->setup.world;
  world.packages.resize(2);  // package_1, package_2
  const world::StaticObject* crate = nullptr;
  for (const world::StaticObject& object : world.statics) {
    if (object.name == "crate") crate = &object;
  }
  EXPECT_NE(crate, nullptr);
  if (crate == nullptr) return nullptr;
  // On the crate's top face (crate 0.5 m high, package 0.12 m).
  world.packages[0].pose.translation() = crate->pose.translation() + Eigen::Vector3d(0, 0, 0.31);
  EXPECT_FALSE(world.InPickArea(world.packages[0].pose.translation()));
  loaded->setup.max_sim_time = kFaultTrialTime;
  return loaded;
}

// With no fault injected at all, the diagnosis is earned from where the packages rest: package 1
// was never picked and rests outside the pick area.
TEST(PickPlaceTrial, APackageOutsideThePickAreaFromTheStartIsOutOfWorkspaceWithoutAnyFault) {
  auto loaded = LoadWithAPackageOnTheCrate();
  ASSERT_TRUE(loaded);
  ASSERT_TRUE(loaded->setup.faults.faults.empty());
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  EXPECT_TRUE(result.faults_injected.empty()) << Faults(result);
  EXPECT_EQ(result.outcome, TrialOutcome::kFailure) << Faults(result);
  EXPECT_EQ(result.failure_mode, failure_mode::kObjectOutOfWorkspace) << Faults(result);
  EXPECT_NE(result.failure_detail.find("package 1 was never picked"), std::string::npos)
      << Faults(result);
  EXPECT_EQ(PickOf(result, 1), nullptr) << Faults(result);
  EXPECT_EQ(result.packages_placed, 1) << Faults(result);  // package 2
}

// A fault that starts but never changes anything is not blamed: the switch is stuck open before
// the robot reaches any plate (its reading never differs from the world's contact), and the
// trial fails for what was observed, package 1 out of the workspace, not gripper_switch_failed.
TEST(PickPlaceTrial, AFaultThatDoesNotTakeEffectIsNotBlamed) {
  auto loaded = LoadWithAPackageOnTheCrate(
      "[faults.gripper_switch_fails_to_detect]\n"
      "window = [0.0, 5.0]\n");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  ASSERT_EQ(result.faults_injected.size(), 1u) << Faults(result);
  EXPECT_EQ(result.faults_injected[0].fault, "gripper_switch_fails_to_detect");
  EXPECT_FALSE(result.faults_injected[0].took_effect) << Faults(result);
  EXPECT_EQ(result.failure_mode, failure_mode::kObjectOutOfWorkspace) << Faults(result);
  EXPECT_EQ(result.packages_placed, 1) << Faults(result);
}

TEST(PickPlaceTrial, CameraStoppingMidPickEndsSafely) {
  // The camera stops during the first pick (the grip starts at ~10 s) and never comes back.
  auto loaded = LoadWithScenario(
      "[faults.camera_stops]\n"
      "window = [12.0, inf]\n");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, 1);
  ExpectSafeFailure(result, "camera_stops", failure_mode::kCameraStopped);
  EXPECT_EQ(result.packages_placed, 0);
}

TEST(PickPlaceTrial, CameraStoppedBeforePickingLands) {
  auto loaded = LoadWithFile("camera_stops.toml");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, 1);
  ExpectSafeFailure(result, "camera_stops", failure_mode::kCameraStopped);
  EXPECT_EQ(result.final_state, "Sorted");
  EXPECT_TRUE(result.picks.empty());
}

TEST(PickPlaceTrial, ManualOverrideMidPickAbortsControllersAndHandsOver) {
  auto loaded = Load();
  ASSERT_TRUE(loaded);
  std::string error;
  auto script = dsl::ParseEventScript(
      "at 0.5 s Takeoff\nonce on enter Hovering StartPicking\nonce on enter Pick ManualOverride\n",
      "<test operator>", &error);
  ASSERT_TRUE(script.has_value()) << error;
  loaded->setup.operator_script = std::move(*script);
  loaded->setup.max_sim_time = kFaultTrialTime;
  const TrialResult result = RunTrial(loaded->setup, kPickSeed);
  EXPECT_EQ(result.final_state, "ManualControl") << Faults(result);
  // The mission declares no outcome for the pilot's hands: incomplete, resting there.
  EXPECT_EQ(result.failure_mode, failure_mode::kMissionIncomplete) << Faults(result);
  EXPECT_NE(result.failure_detail.find("in state ManualControl"), std::string::npos)
      << Faults(result);
  EXPECT_EQ(result.packages_placed, 0);
  const auto& trace = result.trace;
  const auto override_fired = std::find_if(trace.begin(), trace.end(), [](const auto& r) {
    return r.kind == dsl::TraceRecord::Kind::kFired && r.event == "ManualOverride";
  });
  ASSERT_NE(override_fired, trace.end()) << Faults(result);
  EXPECT_EQ(override_fired->from, "Pick");
  EXPECT_EQ(override_fired->to, "ManualControl");
  const bool aborted = std::any_of(trace.begin(), override_fired + 1, [&](const auto& r) {
    return r.kind == dsl::TraceRecord::Kind::kNote && r.event == "abort_controllers" &&
           r.time == override_fired->time;
  });
  EXPECT_TRUE(aborted) << "abort_controllers must run for the ManualOverride row\n"
                       << Faults(result);
}

TEST(PickPlaceTrial, LowBatteryLands) {
  // At 3 s (reaching for the first package) the battery sags below the mission's 25 % threshold.
  auto loaded = LoadWithScenario(
      "[faults.battery_sag]\n"
      "window = [3.0, inf]\n"
      "drop_percent = 85.0\n");
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, 1);
  EXPECT_TRUE(Injected(result, "battery_sag")) << Faults(result);
  EXPECT_TRUE(Fired(result, "LowBattery")) << Faults(result);
  // The battery-return path ends in the mission's declared failure (not a Table 6.4 mode; the
  // diagnosis reads no fault record, and a declared mode is never replaced).
  EXPECT_EQ(result.final_state, "LandedOnLowBattery") << Faults(result);
  EXPECT_EQ(result.outcome, TrialOutcome::kFailure);
  EXPECT_EQ(result.failure_mode, "low_battery") << Faults(result);
  EXPECT_EQ(result.end, TrialEnd::kFinal) << Faults(result);
  EXPECT_NE(result.failure_mode, failure_mode::kCrash);
  EXPECT_LT(result.sim_time, kFaultTrialTime);
  EXPECT_EQ(result.packages_placed, 0);
}

TEST(PickPlaceTrial, SameSeedGivesTheSameResult) {
  auto loaded = LoadWithFile("gripper_fails_to_hold.toml");
  ASSERT_TRUE(loaded);
  const TrialResult first = RunTrial(loaded->setup, 7);
  const TrialResult second = RunTrial(loaded->setup, 7);
  EXPECT_FALSE(first.trace.empty());
  EXPECT_TRUE(first == second) << Summary(first) << "---\n" << Summary(second);
}

TEST(PickPlaceTrial, SameSeedGivesTheSameResultWithTheMpc) {
  auto loaded = Load();
  ASSERT_TRUE(loaded);
  loaded->setup.robot.tracking_controller = TrackingController::kMpc;
  loaded->setup.max_sim_time = 25.0;  // through the first pick: servo, poke, engage
  const TrialResult first = RunTrial(loaded->setup, 3);
  const TrialResult second = RunTrial(loaded->setup, 3);
  EXPECT_GT(first.trackers.mpc_solves, 500);
  EXPECT_TRUE(first == second) << Summary(first) << "---\n" << Summary(second);
}

}  // namespace
}  // namespace sortie::app
