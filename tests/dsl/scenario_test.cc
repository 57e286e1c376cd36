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

constexpr const char* kManyScenarios = R"(mission ../uav_basic.mission
scenario take-off refused on a low battery
guard battery_above = fail
post Takeoff
expect state Landed

scenario take-off allowed when charged
guard battery_above = pass
post Takeoff
expect state TakingOff

scenario starts again from Landed
expect state Hovering
)";

TEST(ScenarioFile, ManyIndependentScenariosEachStartFromTheInitialState) {
  std::string error;
  const auto file = ParseScenarioFile(kManyScenarios, "many.scenario", &error);
  ASSERT_TRUE(file) << error;
  ASSERT_EQ(file->scenarios.size(), 3u);
  EXPECT_EQ(file->scenarios[0].name, "take-off refused on a low battery");
  EXPECT_EQ(file->scenarios[1].line, 7);
  EXPECT_EQ(file->scenarios[2].mission, "../uav_basic.mission");
  const auto runs = RunScenarioFile(*file, testing::UavBasicModel(), &testing::MakeInterpreter);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].failed(), 0);
  EXPECT_EQ(runs[1].failed(), 0);
  ASSERT_EQ(runs[2].failed(), 1);  // a fresh engine: still Landed, not TakingOff
  EXPECT_EQ(runs[2].results[0].failure, "state is Landed");
  // The single-scenario reader refuses a file of several.
  EXPECT_FALSE(ParseScenario(kManyScenarios, "many.scenario", &error));
  EXPECT_NE(error.find("holds 3 scenarios"), std::string::npos) << error;
}

TEST(ScenarioFile, AnUnknownStateInAnExpectationIsAnErrorNotAMismatch) {
  std::string error;
  const auto scenario =
      ParseScenario("mission m\nexpect state Hoverng\nexpect fired Landed --Takeoff--> Flying\n",
                    "u.scenario", &error);
  ASSERT_TRUE(scenario) << error;
  const ScenarioRun run =
      RunScenario(*scenario, testing::UavBasicModel(), &testing::MakeInterpreter);
  ASSERT_EQ(run.errors.size(), 2u);
  EXPECT_EQ(run.errors[0],
            "u.scenario:2: unknown state 'Hoverng' (mission uav_basic has no such "
            "state)");
  EXPECT_NE(run.errors[1].find("u.scenario:3: unknown state 'Flying'"), std::string::npos);
  EXPECT_EQ(run.failed(), 2);
}

// `expect action NAME N times`: N used to be read with atoi, so `-3 times` (negative: "at least
// once") and `one times` (0) passed, and NAME was never checked, so an expectation that a
// misspelt action ran 0 times always held.
TEST(ScenarioFile, AnActionCountIsAWholeNumberAndTheActionOneTheMissionRuns) {
  std::string error;
  for (const char* bad : {"-3", "one", "1.5", "+1", "99999999999"}) {
    EXPECT_FALSE(ParseScenario(std::string("mission m\nexpect action takeoff ") + bad + " times\n",
                               "t.scenario", &error))
        << bad;
    EXPECT_EQ(error,
              std::string("t.scenario:2: expected a whole number of times (0 or more) in 'expect "
                          "action NAME N times', got '") +
                  bad + "'");
  }
  const auto counted =
      ParseScenario("mission m\nexpect action takeoff 0 times\n", "t.scenario", &error);
  ASSERT_TRUE(counted) << error;
  EXPECT_EQ(counted->steps[0].count, 0);

  const auto scenario = ParseScenario(
      "mission m\nexpect action no_such_behaviour 0 times\nexpect action takeoff 0 times\n",
      "u.scenario", &error);
  ASSERT_TRUE(scenario) << error;
  const ScenarioRun run =
      RunScenario(*scenario, testing::UavBasicModel(), &testing::MakeInterpreter);
  ASSERT_EQ(run.errors.size(), 1u);
  EXPECT_EQ(run.errors[0],
            "u.scenario:2: unknown action 'no_such_behaviour' (mission uav_basic runs no such "
            "action)");
}

// `guard NAME = ...` and `internal NAME = ...` script behaviours by name; a name the mission never
// evaluates as a guard or polls as an internal action used to be accepted and silently do
// nothing, so a misspelt `guard batery_above = fail` left the guard passing.
TEST(ScenarioFile, AScriptedGuardOrInternalActionIsOneTheMissionHas) {
  const ScenarioRun run = RunText(
      "mission m\n"
      "guard battery_above = fail\n"  // a row's guard
      "guard goal_valid = pass\n"     // the second call of a row's guard
      "guard batery_above = fail\n"   // misspelt
      "guard landed = pass\n"         // an internal action, not a guard
      "internal landed = once\n"      // a state's `while landed`
      "internal landd = fire\n"       // misspelt
      "internal goal_valid = fire\n"  // a guard, not an internal action
      "internal takeoff = once\n",    // a row action
      testing::UavBasicModel());
  ASSERT_EQ(run.errors.size(), 5u);
  EXPECT_EQ(run.errors[0],
            "t.scenario:4: unknown guard 'batery_above' (mission uav_basic guards no row with it)");
  EXPECT_EQ(run.errors[1],
            "t.scenario:5: unknown guard 'landed' (mission uav_basic guards no row with it)");
  EXPECT_EQ(run.errors[2],
            "t.scenario:7: unknown internal action 'landd' (mission uav_basic has no 'while "
            "landd => EVENT')");
  EXPECT_NE(run.errors[3].find("t.scenario:8: unknown internal action 'goal_valid'"),
            std::string::npos);
  EXPECT_NE(run.errors[4].find("t.scenario:9: unknown internal action 'takeoff'"),
            std::string::npos);
  EXPECT_EQ(run.failed(), 5);

  const ScenarioRun ok = RunText(
      "mission m\nguard battery_above = fail\ninternal battery_low = once\nexpect state "
      "Landed\n",
      testing::UavBasicModel());
  EXPECT_TRUE(ok.errors.empty()) << ok.errors.front();
  EXPECT_EQ(ok.passed(), 1);
}

TEST(ScenarioFile, ANonFiniteEventArgumentIsASyntaxErrorWithItsLine) {
  std::string error;
  EXPECT_FALSE(ParseScenario("mission m\npost Takeoff\npost PositionYaw(x: 1e999 m)\n",
                             "t.scenario", &error));
  EXPECT_EQ(error, "t.scenario:3: number '1e999 m' is out of range (not a finite number)");
  EXPECT_FALSE(ParseScenario("mission m\ninternal altitude_above = fire (height: -1e999)\n",
                             "t.scenario", &error));
  EXPECT_EQ(error, "t.scenario:2: number '-1e999' is out of range (not a finite number)");
}

TEST(ScenarioFile, JunitReportNamesEveryScenarioAndItsFailures) {
  std::string error;
  const auto file = ParseScenarioFile(kManyScenarios, "many.scenario", &error);
  ASSERT_TRUE(file) << error;
  const auto runs = RunScenarioFile(*file, testing::UavBasicModel(), &testing::MakeInterpreter);
  const std::string xml = FormatJunit(*file, runs, "interp");
  EXPECT_EQ(xml.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n", 0), 0u);
  EXPECT_NE(xml.find("<testsuites tests=\"3\" failures=\"1\" errors=\"0\">"), std::string::npos);
  EXPECT_NE(xml.find("<testcase classname=\"../uav_basic.mission [interp]\" name=\"take-off "
                     "refused on a low battery\">"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<failure message=\"many.scenario:13: expect state Hovering: state is "
                     "Landed\">"),
            std::string::npos)
      << xml;
  EXPECT_EQ(xml.find("<error"), std::string::npos);
}

}  // namespace
}  // namespace sortie::dsl
