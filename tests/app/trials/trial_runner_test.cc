// The trial runner knows no task: its stop conditions, and verdicts that come from the mission's
// declared outcomes, shown on missions that are not pick-and-place and on a world without
// packages. Real checker, interpreter, behaviours, robot system, simulated drivers, Bullet.
#include <gtest/gtest.h>

#include <string>

#include "app/behaviours/robot_vocabulary.h"
#include "app/trials/trial_runner.h"
#include "base/check.h"
#include "dsl/checker.h"
#include "dsl/event_script.h"
#include "world/world_file.h"

namespace sortie::app {
namespace {

// Take off, hover three seconds, land: a final state once on the ground.
constexpr const char* kHop = R"(mission hop
robot uav
tick 50 Hz
initial Landed

operator event Takeoff
event Completed
event Touchdown

safe state Landed
state TakingOff {
  while altitude_above(0.5 m) => Completed
  timeout 20 s => Completed
}
state Hovering {
  timeout 3 s => Completed
}
state Landing {
  while landed => Touchdown
  timeout 30 s => Touchdown
}
final state Done

Landed    --Takeoff-->   TakingOff / takeoff
TakingOff --Completed--> Hovering
Hovering  --Completed--> Landing / land
Landing   --Touchdown--> Done
)";

struct Mission {
  dsl::Vocabulary vocabulary;
  dsl::MissionModel model;
};

Mission Check(const std::string& text) {
  Mission mission;
  mission.vocabulary = *RobotVocabulary("uav");
  const dsl::CheckResult result = dsl::CheckMissionText(text, "test.mission", mission.vocabulary,
                                                        dsl::FileSystemImportResolver());
  std::string diagnostics;
  for (const auto& d : result.diagnostics) diagnostics += d.message + "\n";
  EXPECT_TRUE(result.ok()) << diagnostics;
  if (result.model) mission.model = *result.model;
  return mission;
}

// The shipped warehouse with its packages taken away.
world::WorldDescription EmptyWarehouse() {
  world::WorldDescription world =
      world::LoadWorldFile(std::string(SORTIE_SOURCE_DIR) + "/missions/worlds/warehouse.toml");
  world.packages.clear();
  return world;
}

dsl::EventScript Script(const std::string& text) {
  std::string error;
  auto script = dsl::ParseEventScript(text, "<test>", &error);
  EXPECT_TRUE(script.has_value()) << error;
  return script.value_or(dsl::EventScript{});
}

TrialSetup TrialSetupFor(const Mission& mission, const std::string& script) {
  TrialSetup setup;
  setup.model = &mission.model;
  setup.vocabulary = &mission.vocabulary;
  setup.world = EmptyWarehouse();
  setup.operator_script = Script(script);
  setup.max_sim_time = 120.0;
  return setup;
}

void Declare(Mission& mission, const char* state, dsl::Outcome::Kind kind,
             const std::string& mode = "") {
  const int index = mission.model.FindState(state);
  ASSERT_GE(index, 0);
  mission.model.states[index].outcome.kind = kind;
  mission.model.states[index].outcome.failure_mode = mode;
}

dsl::Guard BatteryAbove(const Mission& mission, double level) {
  dsl::Guard guard;
  dsl::BehaviourCall call;
  call.name = "battery_above";
  call.behaviour = mission.vocabulary.Find("battery_above");
  call.arguments = {dsl::Value::Number(level, dsl::Dimension::kRatio)};
  guard.calls.push_back(call);
  guard.nodes.push_back({dsl::GuardNode::Kind::kCall, 0, -1, -1});
  guard.text = "battery_above(" + std::to_string(level) + ")";
  return guard;
}

TEST(TrialRunner, AHopWithADeclaredSuccessEndsWhenTheMissionEndsAndSucceeds) {
  Mission mission = Check(kHop);
  Declare(mission, "Done", dsl::Outcome::Kind::kSuccess);
  const TrialResult result = RunTrial(TrialSetupFor(mission, "at 0.5 s Takeoff\n"), 1);
  EXPECT_EQ(result.end, TrialEnd::kFinal);
  EXPECT_EQ(result.final_state, "Done");
  EXPECT_EQ(result.outcome, TrialOutcome::kSuccess) << result.failure_detail;
  EXPECT_EQ(result.packages_total, 0);
  EXPECT_TRUE(result.picks.empty());
  // Take-off, 3 s of hover, the landing: over long before the 120 s budget.
  EXPECT_GT(result.sim_time, 4.0);
  EXPECT_LT(result.sim_time, 40.0);
}

TEST(TrialRunner, AFailureOutcomeGivesItsFailureMode) {
  Mission mission = Check(kHop);
  Declare(mission, "Done", dsl::Outcome::Kind::kFailure, "landed_early");
  mission.model.states[mission.model.FindState("Done")].outcome.description = "Landed early";
  const TrialResult result = RunTrial(TrialSetupFor(mission, "at 0.5 s Takeoff\n"), 1);
  EXPECT_EQ(result.end, TrialEnd::kFinal);
  EXPECT_EQ(result.outcome, TrialOutcome::kFailure);
  EXPECT_EQ(result.failure_mode, "landed_early");
  EXPECT_EQ(result.failure_detail, "Landed early");
}

TEST(TrialRunner, SuccessConditionsMustAllHoldAtTheFinalState) {
  Mission mission = Check(kHop);
  Declare(mission, "Done", dsl::Outcome::Kind::kSuccess);
  mission.model.success_conditions = {BatteryAbove(mission, 0.1)};
  EXPECT_EQ(RunTrial(TrialSetupFor(mission, "at 0.5 s Takeoff\n"), 1).outcome,
            TrialOutcome::kSuccess);
  mission.model.success_conditions.push_back(BatteryAbove(mission, 1.5));  // never above 150 %
  const TrialResult result = RunTrial(TrialSetupFor(mission, "at 0.5 s Takeoff\n"), 1);
  EXPECT_EQ(result.outcome, TrialOutcome::kFailure);
  EXPECT_EQ(result.failure_mode, failure_mode::kSuccessConditionUnmet);
}

TEST(TrialRunner, AMissionThatNeverReachesItsDeclaredOutcomeIsIncompleteNotSuccess) {
  Mission mission = Check(kHop);
  Declare(mission, "Done", dsl::Outcome::Kind::kSuccess);
  TrialSetup setup =
      TrialSetupFor(mission, "");  // nobody sends Takeoff: it never leaves the ground
  setup.max_sim_time = 5.0;
  const TrialResult result = RunTrial(setup, 1);
  EXPECT_EQ(result.end, TrialEnd::kTimeout);
  EXPECT_NEAR(result.sim_time, 5.0, 0.05);
  EXPECT_EQ(result.outcome, TrialOutcome::kFailure);
  EXPECT_EQ(result.failure_mode, failure_mode::kMissionIncomplete);
}

TEST(TrialRunner, WithoutDeclaredOutcomesTheLegacyPackageVerdictStillDecides) {
  // No outcome anywhere: today's reading (every package, here none, placed and no crash).
  const Mission mission = Check(kHop);
  const TrialResult result = RunTrial(TrialSetupFor(mission, "at 0.5 s Takeoff\n"), 1);
  EXPECT_EQ(result.end, TrialEnd::kFinal);
  EXPECT_EQ(result.outcome, TrialOutcome::kSuccess);
  EXPECT_EQ(result.packages_placed, 0);
  EXPECT_EQ(result.packages_total, 0);
}

constexpr const char* kRest = R"(mission rest
robot uav
initial Landed
operator event Takeoff
event Completed
safe state Landed
state TakingOff {
  while altitude_above(0.5 m) => Completed
}
HOVERING
Landed    --Takeoff-->   TakingOff / takeoff
TakingOff --Completed--> Hovering
)";

std::string Rest(const std::string& hovering) {
  std::string text = kRest;
  text.replace(text.find("HOVERING"), 8, hovering);
  return text;
}

TEST(TrialRunner, RestingInASafeStateWithNothingLeftToComeEndsTheTrial) {
  const Mission mission = Check(Rest("safe state Hovering"));
  TrialSetup setup = TrialSetupFor(mission, "at 0.5 s Takeoff\n");
  setup.safe_wait_limit = 4.0;
  const TrialResult result = RunTrial(setup, 1);
  EXPECT_EQ(result.end, TrialEnd::kSafeWait);
  EXPECT_EQ(result.final_state, "Hovering");
  EXPECT_LT(result.sim_time, 15.0);
}

TEST(TrialRunner, AStateNotDeclaredSafeIsNotWaitedIn) {
  const Mission mission = Check(Rest("state Hovering"));
  TrialSetup setup = TrialSetupFor(mission, "at 0.5 s Takeoff\n");
  setup.safe_wait_limit = 4.0;
  setup.max_sim_time = 20.0;
  const TrialResult result = RunTrial(setup, 1);
  EXPECT_EQ(result.end, TrialEnd::kTimeout);
  EXPECT_NEAR(result.sim_time, 20.0, 0.05);
}

TEST(TrialRunner, AnOperatorEventStillToComeKeepsTheTrialWaiting) {
  const Mission mission = Check(Rest("safe state Hovering"));
  TrialSetup setup = TrialSetupFor(mission, "at 0.5 s Takeoff\nat 18 s Takeoff\n");
  setup.safe_wait_limit = 4.0;
  const TrialResult result = RunTrial(setup, 1);
  // Without the second event it would end 4 s after reaching Hovering (~6 s); it waits for the
  // event at 18 s, and once that is sent (and refused: Hovering has no Takeoff row) nothing is
  // left to come and the wait is long over.
  EXPECT_EQ(result.end, TrialEnd::kSafeWait);
  EXPECT_GE(result.sim_time, 18.0);
  EXPECT_LT(result.sim_time, 18.1);
}

TEST(TrialRunner, LandingBackInTheInitialStateAfterFlyingEndsTheTrial) {
  const Mission mission = Check(R"(mission circuit
robot uav
initial Landed
operator event Takeoff
event Completed
event Touchdown
safe state Landed
state TakingOff {
  while altitude_above(0.5 m) => Completed
}
state Landing {
  while landed => Touchdown
}
Landed    --Takeoff-->   TakingOff / takeoff
TakingOff --Completed--> Landing / land
Landing   --Touchdown--> Landed
)");
  const TrialResult result = RunTrial(TrialSetupFor(mission, "at 0.5 s Takeoff\n"), 1);
  EXPECT_EQ(result.end, TrialEnd::kLanded);
  EXPECT_EQ(result.final_state, "Landed");
  EXPECT_LT(result.sim_time, 40.0);
}

TEST(TrialRunner, AnEngineTheMissionCannotHaveIsBadInputNotACrash) {
  Mission mission = Check(kHop);
  TrialSetup setup = TrialSetupFor(mission, "at 0.5 s Takeoff\n");
  setup.engine = EngineKind::kMsm;  // `hop` is not compiled into this sortie
  EXPECT_THROW(RunTrial(setup, 1), sortie::InputError);
}

TEST(TrialRunner, SameSeedSameTrialBitForBit) {
  Mission mission = Check(kHop);
  Declare(mission, "Done", dsl::Outcome::Kind::kSuccess);
  const TrialSetup setup = TrialSetupFor(mission, "at 0.5 s Takeoff\n");
  EXPECT_EQ(RunTrial(setup, 7), RunTrial(setup, 7));
}

}  // namespace
}  // namespace sortie::app
