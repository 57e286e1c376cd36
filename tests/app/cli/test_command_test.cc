// `sortie test` (issue 15): every scenario of a multi-scenario file runs and is reported by name,
// `--format junit` writes one JUnit document, scenario-file errors and an `--engine msm` whose
// machine cannot be compiled are bad input (exit 2, never a FAIL with exit 1), `--set` reaches the
// mission.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/commands.h"

namespace sortie::app {
namespace {

namespace fs = std::filesystem;

struct CommandRun {
  int code;
  std::string out;
  std::string err;
};

CommandRun SortieTest(std::vector<std::string> args) {
  std::ostringstream out, err;
  const int code = TestCommand({std::move(args), out, err});
  return {code, out.str(), err.str()};
}

// A mission that is not in missions/ (no compiled-in machine), with a parameter.
constexpr const char* kMission = R"(mission scratch_test
robot uav
tick 50 Hz
initial Idle
operator event Go
event Done
param wait = 2 s
state Idle
state Busy { timeout wait => Done }
final state Finished success
Idle --Go--> Busy
Busy --Done--> Finished
)";

class TestCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(SORTIE_BINARY_DIR) / "test_command_test" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Write("scratch.mission", kMission);
  }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }
  fs::path dir_;
};

constexpr const char* kTwoScenarios = R"(mission scratch.mission
scenario goes and finishes
post Go
expect state Busy
advance 2 s
expect fired Busy --Done--> Finished
expect finished

scenario starts idle again
expect state Idle
)";

TEST_F(TestCommandTest, EveryScenarioOfAFileRunsFromTheInitialStateAndIsNamed) {
  const std::string file = Write("two.scenario", kTwoScenarios);
  const CommandRun run = SortieTest({file, "--engine", "interp"});
  EXPECT_EQ(run.code, kExitOk) << run.out << run.err;
  EXPECT_NE(run.out.find("2 scenarios"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("scenario 'goes and finishes' [interp]"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("scenario 'starts idle again' [interp]"), std::string::npos) << run.out;
  // The second scenario passes only because it starts over from Idle.
  EXPECT_NE(run.out.find("4 passed, 0 failed"), std::string::npos) << run.out;
}

TEST_F(TestCommandTest, AFailedExpectationInTheSecondScenarioExitsOne) {
  std::string text = kTwoScenarios;
  text += "expect state Busy\n";
  const CommandRun run = SortieTest({Write("fails.scenario", text), "--engine", "interp"});
  EXPECT_EQ(run.code, kExitFailure) << run.out;
  EXPECT_NE(run.out.find("4 passed, 1 failed"), std::string::npos) << run.out;
}

TEST_F(TestCommandTest, SetOverridesTheMissionsParameter) {
  // With wait = 5 s the timeout has not fired after 2 s.
  const std::string file = Write("two.scenario", kTwoScenarios);
  const CommandRun run = SortieTest({file, "--engine", "interp", "--set", "wait=5s"});
  EXPECT_EQ(run.code, kExitFailure) << run.out << run.err;
  EXPECT_NE(run.out.find("FAIL [interp]"), std::string::npos) << run.out;
}

TEST_F(TestCommandTest, ABadSetIsBadInputExitingTwo) {
  const std::string file = Write("two.scenario", kTwoScenarios);
  const CommandRun unknown = SortieTest({file, "--engine", "interp", "--set", "wiat=5s"});
  EXPECT_EQ(unknown.code, kExitUsage);
  EXPECT_NE(unknown.err.find("--set:1:1: error[E051]"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("did you mean 'wait'"), std::string::npos) << unknown.err;
  const CommandRun unit = SortieTest({file, "--engine", "interp", "--set", "wait=5m"});
  EXPECT_EQ(unit.code, kExitUsage);
  EXPECT_NE(unit.err.find("error[E052]"), std::string::npos) << unit.err;
}

TEST_F(TestCommandTest, JunitIsOneDocumentWithATestcasePerScenario) {
  std::string text = kTwoScenarios;
  text += "expect state Busy\n";
  const CommandRun run =
      SortieTest({Write("fails.scenario", text), "--engine", "interp", "--format", "junit"});
  EXPECT_EQ(run.code, kExitFailure);
  EXPECT_EQ(run.out.rfind("<?xml", 0), 0u) << run.out;
  EXPECT_NE(run.out.find("<testsuites tests=\"2\" failures=\"1\" errors=\"0\">"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("<testcase classname=\"scratch.mission [interp]\" name=\"goes and "
                         "finishes\">\n    </testcase>"),
            std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("name=\"starts idle again\">\n      <failure"), std::string::npos)
      << run.out;
  EXPECT_EQ(run.out.find("PASS"), std::string::npos) << "the text report is not mixed in";
  EXPECT_NE(run.err.find("4 passed, 1 failed"), std::string::npos) << run.err;
}

TEST_F(TestCommandTest, AnUnknownStateInAScenarioIsAnErrorExitingTwoNotAFailure) {
  const std::string file = Write("unknown.scenario",
                                 "mission scratch.mission\nscenario a\npost Go\nexpect state "
                                 "Bussy\n");
  const CommandRun run = SortieTest({file, "--engine", "interp"});
  EXPECT_EQ(run.code, kExitUsage) << run.out << run.err;
  EXPECT_NE(run.err.find("unknown.scenario:4: unknown state 'Bussy'"), std::string::npos)
      << run.err;
}

TEST_F(TestCommandTest, AnUnknownGuardOrInternalActionInAScenarioIsAnErrorExitingTwo) {
  Write("guarded.mission", R"(mission guarded_test
robot uav
tick 50 Hz
initial Idle
operator event Go
event Done
state Idle
state Busy { while landed => Done }
final state Finished success
Idle --Go--> Busy [battery_above(30 %)]
Busy --Done--> Finished
)");
  const std::string known =
      Write("known.scenario",
            "mission guarded.mission\nguard battery_above = pass\ninternal landed = once\npost "
            "Go\ntick 2\nexpect state Finished\n");
  const CommandRun ok = SortieTest({known, "--engine", "interp"});
  EXPECT_EQ(ok.code, 0) << ok.out << ok.err;

  const std::string file =
      Write("unknown.scenario",
            "mission guarded.mission\nscenario a\nguard battery_abov = fail\npost Go\ninternal "
            "landing = once\ntick\n");
  const CommandRun run = SortieTest({file, "--engine", "interp"});
  EXPECT_EQ(run.code, kExitUsage) << run.out << run.err;
  EXPECT_NE(run.err.find("unknown.scenario:3: unknown guard 'battery_abov'"), std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("unknown.scenario:5: unknown internal action 'landing'"),
            std::string::npos)
      << run.err;
}

TEST_F(TestCommandTest, AMalformedScenarioFileExitsTwo) {
  const std::string file = Write("bad.scenario", "mission scratch.mission\nexpect statte Idle\n");
  const CommandRun run = SortieTest({file});
  EXPECT_EQ(run.code, kExitUsage);
  EXPECT_NE(run.err.find("bad.scenario:2:"), std::string::npos) << run.err;
}

// Sets an environment variable for one test and restores it.
class ScopedVariable {
 public:
  ScopedVariable(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedVariable() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// `--engine msm` compiles a machine on demand (tests/app/cli/msm_on_demand_test.sh does that for
// real); a machine that cannot be compiled — here, no compiler — refuses the file.
TEST_F(TestCommandTest, EngineMsmForAMissionWhoseMachineCannotBeCompiledRefusesWithExitTwo) {
  const std::string file = Write("two.scenario", kTwoScenarios);
  const ScopedVariable cache("XDG_CACHE_HOME", (dir_ / "cache").string());
  const ScopedVariable no_sortie_cxx("SORTIE_CXX", "");
  const ScopedVariable compiler("CXX", (dir_ / "no-such-c++").string());
  const CommandRun run = SortieTest({file, "--engine", "msm"});
  EXPECT_EQ(run.code, kExitUsage) << run.out;
  EXPECT_NE(run.err.find("--engine msm: the C++ compiler '" + (dir_ / "no-such-c++").string() +
                         "' ($CXX) cannot be run"),
            std::string::npos)
      << run.err;
  EXPECT_EQ(run.out.find("FAIL"), std::string::npos) << run.out;
}

TEST_F(TestCommandTest, BothEnginesRunTheShippedScenarios) {
  const std::string scenarios = std::string(SORTIE_SOURCE_DIR) + "/missions/tests/";
  const CommandRun run =
      SortieTest({scenarios + "uav_basic.scenario", scenarios + "pick_place.scenario"});
  EXPECT_EQ(run.code, kExitOk) << run.out << run.err;
  EXPECT_NE(run.out.find("PASS [msm]"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("FAIL"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace sortie::app
