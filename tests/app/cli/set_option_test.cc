// `--set NAME=VALUE` on check, compile and run (issue 15): a mission parameter replaced for one
// run, bad names and values refused with a located diagnostic and exit 2, and the values a
// campaign ran with recorded in the trial database.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "app/trials/trial_database.h"

namespace sortie::app {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int code;
  std::string out;
  std::string err;
};

CliResult Sortie(std::vector<std::string> args) {
  args.insert(args.begin(), "sortie");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int code = Main(static_cast<int>(argv.size()), argv.data(), out, err);
  return {code, out.str(), err.str()};
}

// Takes off, hovers `hover` and lands (uav robot on the shipped warehouse world).
const std::string kMission = std::string(R"(mission set_test
robot uav
world ")") + SORTIE_SOURCE_DIR +
                             R"(/missions/worlds/warehouse.toml"
tick 50 Hz
initial Landed
operator event Takeoff
event Up
event Down
param hover = 1 s
param height = 0.5 m
safe state Landed
state TakingOff {
  while altitude_above(height) => Up
  timeout 15 s => Down
}
state Hovering { timeout hover => Down }
state Landing { while landed => Down  timeout 30 s => Down }
final state Done success
Landed --Takeoff--> TakingOff / takeoff
TakingOff --Up--> Hovering
TakingOff --Down--> Landing / land
Hovering --Down--> Landing / land
Landing --Down--> Done
operator {
  at 0.5 s Takeoff
}
)";

class SetOptionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(SORTIE_BINARY_DIR) / "set_option_test" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    mission_ = (dir_ / "set.mission").string();
    std::ofstream(mission_, std::ios::binary) << kMission;
  }
  std::string Db() const { return (dir_ / "trials.db").string(); }
  fs::path dir_;
  std::string mission_;
};

TEST_F(SetOptionTest, CheckAcceptsAGoodOverrideAndRefusesBadOnesWithExitTwo) {
  EXPECT_EQ(Sortie({"check", mission_, "--set", "hover=2.5s", "--set", "height=80cm"}).code,
            kExitOk);
  const CliResult unknown = Sortie({"check", mission_, "--set", "hovr=2s"});
  EXPECT_EQ(unknown.code, kExitUsage);
  EXPECT_NE(unknown.err.find("--set:1:1: error[E051]: mission has no parameter 'hovr'"),
            std::string::npos)
      << unknown.err;
  const CliResult unit = Sortie({"check", mission_, "--set", "hover=2m"});
  EXPECT_EQ(unit.code, kExitUsage);
  EXPECT_NE(unit.err.find("error[E052]"), std::string::npos) << unit.err;
  const CliResult text = Sortie({"check", mission_, "--set", "hover"});
  EXPECT_EQ(text.code, kExitUsage);
  EXPECT_NE(text.err.find("error[E053]"), std::string::npos) << text.err;
}

TEST_F(SetOptionTest, AMissionErrorStillExitsOneWhileTheOverridesAreFine) {
  const std::string broken = (dir_ / "broken.mission").string();
  std::ofstream(broken) << "mission b\nrobot uav\ninitial A\nparam t = 1 s\nstate A { timeout t "
                           "=> Nope }\n";
  EXPECT_EQ(Sortie({"check", broken, "--set", "t=2s"}).code, kExitFailure);
}

TEST_F(SetOptionTest, CompileBakesTheOverriddenValueIntoTheMachine) {
  const CliResult plain = Sortie({"compile", mission_});
  const CliResult set = Sortie({"compile", mission_, "--set", "hover=7s"});
  ASSERT_EQ(plain.code, kExitOk) << plain.err;
  ASSERT_EQ(set.code, kExitOk) << set.err;
  EXPECT_NE(plain.out, set.out);
  EXPECT_EQ(Sortie({"compile", mission_, "--set", "hover=7"}).code, kExitUsage);
}

TEST_F(SetOptionTest, RunFliesWithTheOverrideAndTheCampaignRecordsIt) {
  const CliResult run = Sortie({"run", mission_, "--db", Db(), "--set", "hover=3s"});
  ASSERT_EQ(run.code, kExitOk) << run.out << run.err;
  TrialDatabase::Options read_only;
  read_only.mode = TrialDatabase::Mode::kReadOnly;
  const TrialDatabase database(Db(), read_only);
  const std::vector<CampaignParameter> recorded = database.CampaignParameters(1);
  ASSERT_EQ(recorded.size(), 2u);
  EXPECT_EQ(recorded[0], (CampaignParameter{"hover", "3s", true}));
  EXPECT_EQ(recorded[1], (CampaignParameter{"height", "0.5 m", false}));
  // The hover lasted 3 s instead of 1 s: the trial is about 2 s longer than without --set.
  const auto with_set = database.ReadTrial(1, 0);
  ASSERT_TRUE(with_set.has_value());
  ASSERT_EQ(Sortie({"run", mission_, "--db", Db()}).code, kExitOk);
  const TrialDatabase again(Db(), read_only);
  const auto without = again.ReadTrial(2, 0);
  ASSERT_TRUE(without.has_value());
  EXPECT_NEAR(with_set->result.sim_time - without->result.sim_time, 2.0, 0.1);
  EXPECT_FALSE(again.CampaignParameters(2)[0].overridden);
}

TEST_F(SetOptionTest, RunRefusesABadOverrideBeforeWritingAnything) {
  const CliResult run = Sortie({"run", mission_, "--db", Db(), "--set", "height=2s"});
  EXPECT_EQ(run.code, kExitUsage);
  EXPECT_NE(run.err.find("--set:1:1: error[E052]"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(Db()));
}

TEST_F(SetOptionTest, ResumeReappliesTheRecordedOverridesAndRefusesOthers) {
  ASSERT_EQ(Sortie({"run", mission_, "--db", Db(), "--trials", "1", "--set", "hover=2s"}).code,
            kExitOk);
  const CliResult other = Sortie({"run", "--resume", "1", "--db", Db(), "--set", "hover=4s"});
  EXPECT_EQ(other.code, kExitUsage);
  EXPECT_NE(other.err.find("was run with --set 'hover=2s'"), std::string::npos) << other.err;
  EXPECT_EQ(Sortie({"run", "--resume", "1", "--db", Db()}).code, kExitOk);
}

}  // namespace
}  // namespace sortie::app
