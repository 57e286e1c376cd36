#include "dsl/scenario.h"

#include <gtest/gtest.h>

#include "tests/dsl/engine_test_support.h"

namespace sortie::dsl {
namespace {

ScenarioRun RunText(const std::string& text, const MissionModel& model) {
  std::string error;
  auto scenario = ParseScenario(text, "t.scenario", &error);
  EXPECT_TRUE(scenario) << error;
  if (!scenario) return {};
  return RunScenario(*scenario, model, &testing::MakeInterpreter);
}

TEST(Scenario, PassingExpectationsAreCountedInOrder) {
  const ScenarioRun run = RunText(
      "mission m.mission\n"
      "guard battery_above = fail\n"
      "post Takeoff\n"
      "expect rejected Takeoff in Landed because \"battery_above\"\n"
      "guard battery_above = pass\n"
      "post Takeoff\n"
      "expect fired Landed --Takeoff--> TakingOff\n"
      "advance 15 s\n"
      "expect timeout in TakingOff\n"
      "expect fired TakingOff --Abort--> Hovering\n"
      "expect action abort_controller 1 times\n"
      "expect state Hovering\n",
      testing::UavBasicModel());
  EXPECT_EQ(run.passed(), 6);
  EXPECT_EQ(run.failed(), 0);
  EXPECT_EQ(run.first_failure_record, -1);
}

TEST(Scenario, FailuresSayWhyAndPointIntoTheTrace) {
  const ScenarioRun run = RunText(
      "mission m.mission\n"
      "post Takeoff\n"
      "expect state Hovering\n"
      "expect fired Landed --Land--> Landing\n",
      testing::UavBasicModel());
  ASSERT_EQ(run.results.size(), 2u);
  EXPECT_FALSE(run.results[0].passed);
  EXPECT_EQ(run.results[0].failure, "state is TakingOff");
  EXPECT_EQ(run.results[0].line, 3);
  EXPECT_FALSE(run.results[1].passed);
  EXPECT_GE(run.first_failure_record, 0);
  EXPECT_NE(TraceAround(run.trace, run.first_failure_record).find(">>"), std::string::npos);
}

TEST(Scenario, SyntaxErrorsNameTheLine) {
  std::string error;
  EXPECT_FALSE(ParseScenario("mission m\nexpect colour Blue\n", "t.scenario", &error));
  EXPECT_EQ(error, "t.scenario:2: unknown expectation 'colour'");
  EXPECT_FALSE(ParseScenario("post Takeoff\n", "t.scenario", &error));
  EXPECT_EQ(error, "t.scenario: missing 'mission PATH' line");
}

}  // namespace
}  // namespace sortie::dsl
