// Regression tests for the defects of issue 15 item 8 and issue 17 (dsl items): each failed
// before its fix.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "dsl/checker.h"
#include "dsl/clock.h"
#include "dsl/event_script.h"
#include "dsl/interpreter.h"
#include "dsl/scenario.h"
#include "dsl/scenario_host.h"
#include "dsl/vector_trace_sink.h"
#include "tests/dsl/sample_missions.h"
#include "tests/dsl/test_vocabulary.h"

namespace sortie::dsl {
namespace {

CheckResult Check(std::string_view text) {
  static const Vocabulary vocabulary = testing::TestVocabulary();
  return CheckMissionText(text, "m.mission", vocabulary, InMemoryImportResolver({}));
}

std::unique_ptr<Engine> MakeInterpreter(const MissionModel& model, BehaviourHost& host,
                                        MissionClock& clock) {
  return std::make_unique<Interpreter>(model, host, clock);
}

ScenarioRun RunText(const std::string& text, const MissionModel& model) {
  std::string error;
  const auto scenario = ParseScenario(text, "s.scenario", &error);
  EXPECT_TRUE(scenario) << error;
  if (!scenario) return {};
  return RunScenario(*scenario, model, &MakeInterpreter);
}

std::string Failures(const ScenarioRun& run) {
  std::string out;
  for (const auto& r : run.results) {
    if (!r.passed) out += std::to_string(r.line) + ": " + r.text + ": " + r.failure + "\n";
  }
  return out;
}

// "advance 10 ms" (half a 50 Hz tick) and "advance 1.01 s" used to set the ManualClock into the
// past and abort the whole run.
TEST(KnownDefects, AdvanceByLessThanATickOrOffTheTickGridKeepsTimeMovingForward) {
  const ScenarioRun run = RunText(R"(mission m.mission
advance 10 ms
advance 1.01 s
advance 10 ms
expect state Landed
)",
                                  testing::UavBasicModel());
  EXPECT_EQ(run.failed(), 0) << Failures(run);
  EXPECT_TRUE(run.errors.empty());
}

// A 15 s timeout entered at t = k/50 s must fire at the tick k + 750 exactly, for every k: mission
// time used to accumulate 0.02 s steps in floating point and 13 of 121 entry times fired a tick
// late (16.06 s instead of 16.04 s for k = 52).
TEST(KnownDefects, ATimeoutFiresOnItsTickForEveryEntryTime) {
  std::vector<int> late;  // the entry ticks whose timeout did not fire on tick k + 750
  std::string first_failure;
  for (int k = 0; k <= 120; ++k) {
    const ScenarioRun run = RunText("mission m.mission\nguard battery_above = pass\n" +
                                        (k > 0 ? "tick " + std::to_string(k) + "\n" : "") +
                                        "post Takeoff\ntick 749\nexpect state TakingOff\n"
                                        "tick 1\nexpect timeout in TakingOff\n",
                                    testing::UavBasicModel());
    if (run.failed() == 0 && run.errors.empty()) continue;
    if (late.empty()) first_failure = "entered at tick " + std::to_string(k) + "\n" + Failures(run);
    late.push_back(k);
  }
  EXPECT_TRUE(late.empty()) << late.size() << " of 121 entry ticks fired late, e.g. "
                            << first_failure;
}

TEST(KnownDefects, AnInternalRowShadowingAnAirborneAbortRowIsLinted) {
  const CheckResult result = Check(R"(mission m
robot test_bot
initial A
operator event Go
operator abort event Abort
airborne group air = B
safe state A
state B
A --Go--> B
B --Abort--> internal / stop
any air --Abort--> A
)");
  bool found = false;
  for (const Diagnostic& d : result.diagnostics)
    found = found || (d.code == "W011" && d.location.line == 10);
  EXPECT_TRUE(found);
}

TEST(KnownDefects, ALoopOfStatesWithoutRetryOrRecoveryIsLinted) {
  const CheckResult result = Check(R"(mission m
robot test_bot
initial A
event Failed
event Done
state A { while failed => Failed }
state B { while done => Done }
A --Failed--> B
B --Done--> A
)");
  ASSERT_TRUE(result.ok());
  bool found = false;
  for (const Diagnostic& d : result.diagnostics) found = found || d.code == "W012";
  EXPECT_TRUE(found);
}

TEST(KnownDefects, DiagnosticsComeInLineOrderAndASyntaxErrorCausesNoPhantomE027) {
  const CheckResult result = Check(R"(mission m
robot test_bot
initial A
operator event Go
event Done
state A { while done => Done }
state B
A --Done-> B
A --Go--> Bee
B --Go--> Cee
)");
  std::vector<int> lines;
  for (const Diagnostic& d : result.diagnostics) {
    EXPECT_NE(d.code, "E027") << FormatDiagnostic(d);
    lines.push_back(d.location.line);
  }
  EXPECT_TRUE(std::is_sorted(lines.begin(), lines.end()));
  ASSERT_GE(result.diagnostics.size(), 3u);
  EXPECT_EQ(result.diagnostics[0].location.line, 8);  // the malformed arrow comes first
}

TEST(KnownDefects, AFractionForAPercentageSuggestsThePercentage) {
  const CheckResult result = Check(R"(mission m
robot test_bot
initial A
operator event Go
state A
state B
A --Go--> B [level_above(0.3)]
)");
  ASSERT_FALSE(result.diagnostics.empty());
  EXPECT_EQ(result.diagnostics[0].code, "E023");
  EXPECT_EQ(result.diagnostics[0].hint, "write `30 %`");
}

TEST(KnownDefects, AOneLetterStateGetsNoGuessAtAnotherOneLetterState) {
  const CheckResult result = Check(R"(mission m
robot test_bot
initial A
operator event Go
state A
A --Go--> B
)");
  ASSERT_FALSE(result.diagnostics.empty());
  EXPECT_EQ(result.diagnostics[0].code, "E010");
  EXPECT_EQ(result.diagnostics[0].hint.find("'A'"), std::string::npos)
      << result.diagnostics[0].hint;
}

TEST(KnownDefects, SlashSlashCommentsSayThatCommentsStartWithHash) {
  const CheckResult result = Check("mission m\n// a comment\n");
  bool found = false;
  for (const Diagnostic& d : result.diagnostics) {
    if (d.code == "E003" && d.location.line == 2) {
      found = true;
      EXPECT_NE(d.hint.find("comments start with '#'"), std::string::npos) << FormatDiagnostic(d);
    }
  }
  EXPECT_TRUE(found);
}

TEST(KnownDefects, TickRatesOutOfRangeAreRefusedWithoutUndefinedConversions) {
  for (const char* tick : {"tick 1e30", "tick 1e30 Hz", "tick 1e-20 Hz", "tick 2000 Hz"}) {
    const CheckResult result =
        Check(std::string("mission m\nrobot test_bot\ninitial A\nstate A\n") + tick + "\n");
    EXPECT_FALSE(result.ok()) << tick;
    ASSERT_FALSE(result.diagnostics.empty()) << tick;
  }
  const CheckResult unitless = Check("mission m\nrobot test_bot\ninitial A\nstate A\ntick 1e30\n");
  EXPECT_EQ(unitless.diagnostics[0].hint, "write `tick 1e+30 Hz`");
  EXPECT_TRUE(Check("mission m\nrobot test_bot\ninitial A\nstate A\ntick 1000 Hz\n").ok());
}

TEST(KnownDefects, AHugeOneLineMissionEchoesABoundedExcerpt) {
  std::string text = "mission m\nstate A " + std::string(1 << 20, 'x') + " $$\n";
  const CheckResult result = Check(text);
  ASSERT_FALSE(result.diagnostics.empty());
  for (const Diagnostic& d : result.diagnostics) {
    EXPECT_LE(d.source_line.size(), kMaxEchoedLine);
    EXPECT_LE(FormatDiagnostic(d).size(),
              2 * kMaxEchoedLine + d.message.size() + d.hint.size() + 100);
  }
}

// What an event script is checked for before anything runs: its syntax (ParseEventScript) and, with
// its lines, what the mission cannot play (CheckEventScript). That `sortie run --events` runs both
// when it reads the file, and exits 2, is RunCommandTest.
// AnEventScriptTheMissionCannotPlayIsRefusedWithFileLineAndCodeBeforeAnyTrial (tests/app/cli).
TEST(KnownDefects, EventScriptSyntaxAndMissionProblemsAreFoundWithTheirLines) {
  std::string error;
  EXPECT_FALSE(ParseEventScript("on enter Hovering after -1 s Land\n", "e.events", &error));
  EXPECT_NE(error.find("e.events:1:"), std::string::npos) << error;
  EXPECT_FALSE(ParseEventScript("at 1e999 s Land\n", "e.events", &error));
  EXPECT_NE(error.find("finite"), std::string::npos) << error;
  const auto script = ParseEventScript(
      "at 1 s Takeof\non enter Hover Land\nat 2 s PositionYaw(x: 1 m)\n", "e.events", &error);
  ASSERT_TRUE(script) << error;
  const auto problems = CheckEventScript(testing::UavBasicModel(), *script);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0].code, "E011");
  EXPECT_EQ(problems[0].line, 1);
  EXPECT_EQ(problems[1].code, "E010");
  EXPECT_EQ(problems[1].line, 2);
  EXPECT_EQ(problems[2].code, "E043");
  EXPECT_EQ(problems[2].line, 3);
}

TEST(KnownDefects, ASecondMissionLineInAScenarioIsRefusedWithItsLine) {
  std::string error;
  EXPECT_FALSE(ParseScenario("mission a.mission\nmission b.mission\n", "s.scenario", &error));
  EXPECT_NE(error.find("s.scenario:2:"), std::string::npos) << error;
}

}  // namespace
}  // namespace sortie::dsl
