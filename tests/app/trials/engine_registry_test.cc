// The engine registry: choosing the interpreter or a compiled Boost.MSM machine for a checked
// mission, and refusing a machine that is missing or stale.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "app/behaviours/robot_vocabulary.h"
#include "app/trials/engine_registry.h"
#include "dsl/clock.h"
#include "dsl/scenario_host.h"

namespace sortie::app {
namespace {

dsl::MissionModel ShippedModel(const std::string& name) {
  const RobotMissionCheck check =
      CheckMissionForRobot(std::string(SORTIE_SOURCE_DIR) + "/missions/" + name + ".mission", "");
  EXPECT_TRUE(check.result.ok());
  return check.result.model.value_or(dsl::MissionModel{});
}

TEST(EngineRegistry, ParsesEngineNames) {
  EXPECT_EQ(ParseEngineKind("interp"), EngineKind::kInterpreter);
  EXPECT_EQ(ParseEngineKind("interpreter"), EngineKind::kInterpreter);
  EXPECT_EQ(ParseEngineKind("msm"), EngineKind::kMsm);
  EXPECT_FALSE(ParseEngineKind("boost").has_value());
  EXPECT_STREQ(EngineKindName(EngineKind::kMsm), "msm");
  EXPECT_STREQ(EngineKindName(EngineKind::kInterpreter), "interp");
}

TEST(EngineRegistry, EveryShippedMissionIsCompiledInAndFound) {
  const std::vector<std::string> names = CompiledMissionNames();
  for (const char* mission : {"pick_place", "uav_basic", "visual_servo"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), mission), names.end()) << mission;
    std::string error;
    EXPECT_NE(FindCompiledMachine(ShippedModel(mission), &error), nullptr) << error;
  }
}

TEST(EngineRegistry, AStaleOrUnknownMachineIsRefusedWithAReason) {
  dsl::MissionModel changed = ShippedModel("uav_basic");
  // The mission changed since the build: the take-off row's guard now asks for 99 % battery.
  ASSERT_TRUE(changed.transitions[0].guard.has_value());
  changed.transitions[0].guard->calls[0].arguments[0].number = 0.99;
  std::string error;
  EXPECT_EQ(FindCompiledMachine(changed, &error), nullptr);
  EXPECT_NE(error.find("stale"), std::string::npos) << error;

  dsl::MissionModel unknown = ShippedModel("uav_basic");
  unknown.name = "not_shipped";
  error.clear();
  EXPECT_EQ(FindCompiledMachine(unknown, &error), nullptr);
  EXPECT_NE(error.find("not compiled into this sortie"), std::string::npos) << error;

  dsl::ScriptedHost host;
  dsl::ManualClock clock;
  error.clear();
  EXPECT_EQ(MakeEngine(EngineKind::kMsm, unknown, host, clock, &error), nullptr);
  EXPECT_FALSE(error.empty());
  EXPECT_NE(MakeEngine(EngineKind::kInterpreter, unknown, host, clock, &error), nullptr);
}

TEST(EngineRegistry, BothEnginesStartTheSameMissionInItsInitialState) {
  const dsl::MissionModel model = ShippedModel("uav_basic");
  dsl::ScriptedHost host;
  dsl::ManualClock clock;
  std::string error;
  for (EngineKind kind : {EngineKind::kInterpreter, EngineKind::kMsm}) {
    auto engine = MakeEngine(kind, model, host, clock, &error);
    ASSERT_NE(engine, nullptr) << error;
    engine->Start();
    EXPECT_EQ(engine->state(), model.initial_state) << EngineKindName(kind);
  }
}

}  // namespace
}  // namespace sortie::app
