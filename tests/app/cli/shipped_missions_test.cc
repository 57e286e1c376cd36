// The shipped missions beyond pick-and-place (issue 15), flown with `sortie run` on the shipped
// warehouse world: a few seeded trials each, with the success the mission declares; their
// scenario files pass `sortie test` on both engines.
#include <gtest/gtest.h>
#include <algorithm>

#include <filesystem>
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

const std::string kMissions = std::string(SORTIE_SOURCE_DIR) + "/missions/";

class ShippedMissionTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    // One directory per test and mission: ctest runs a mission's tests in parallel.
    std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(test.begin(), test.end(), '/', '_');
    dir_ = fs::path(SORTIE_BINARY_DIR) / "shipped_missions_test" / GetParam() / test;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string Db() const { return (dir_ / "trials.db").string(); }
  fs::path dir_;
};

TEST_P(ShippedMissionTest, ThreeTrialsOnTheWarehouseReachTheDeclaredSuccess) {
  const std::string mission = kMissions + GetParam() + ".mission";
  const CliResult run = Sortie({"run", mission, "--db", Db(), "--trials", "3", "--jobs", "1"});
  EXPECT_EQ(run.code, kExitOk) << run.out << run.err;
  TrialDatabase::Options read_only;
  read_only.mode = TrialDatabase::Mode::kReadOnly;
  const TrialDatabase database(Db(), read_only);
  for (int trial = 0; trial < 3; ++trial) {
    const auto stored = database.ReadTrial(1, trial);
    ASSERT_TRUE(stored.has_value());
    EXPECT_EQ(stored->result.outcome, TrialOutcome::kSuccess)
        << "trial " << trial << ": " << stored->result.failure_mode << " "
        << stored->result.failure_detail;
    // The success is a declared final state's, reached in the trace.
    ASSERT_FALSE(stored->result.trace.empty());
    EXPECT_EQ(stored->result.trace.back().kind, dsl::TraceRecord::Kind::kFinal);
  }
}

TEST_P(ShippedMissionTest, ItsScenarioFilePassesOnBothEngines) {
  const CliResult test = Sortie({"test", kMissions + "tests/" + GetParam() + ".scenario"});
  EXPECT_EQ(test.code, kExitOk) << test.out << test.err;
  EXPECT_NE(test.out.find("PASS [msm]"), std::string::npos) << test.out;
  EXPECT_NE(test.out.find("PASS [interp]"), std::string::npos) << test.out;
  EXPECT_EQ(test.out.find("FAIL"), std::string::npos) << test.out;
  EXPECT_EQ(test.out.find("msm skipped"), std::string::npos) << test.out;
}

INSTANTIATE_TEST_SUITE_P(Missions, ShippedMissionTest,
                         ::testing::Values("inspection", "sensor_placement", "shelf_watch"));

// The route is a parameter: a shorter route set on the command line flies fewer waypoints.
TEST(ShippedMissions, TheInspectionRouteIsSetFromTheCommandLine) {
  const fs::path dir = fs::path(SORTIE_BINARY_DIR) / "shipped_missions_test" / "route";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string db = (dir / "trials.db").string();
  const CliResult run =
      Sortie({"run", kMissions + "inspection.mission", "--db", db, "--trace", "--set",
              "route=[(-1 m, 1 m, 1.2 m, 0 deg), (0.5 m, 0.4 m, 1.5 m, 90 deg)]"});
  EXPECT_EQ(run.code, kExitOk) << run.out << run.err;
  EXPECT_NE(run.out.find("waypoint 2 of 2"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("waypoint 3 of"), std::string::npos) << run.out;
  const CliResult wrong = Sortie(
      {"run", kMissions + "inspection.mission", "--db", db, "--set", "route=[(-1 m, 1 m, 1.2 m)]"});
  EXPECT_EQ(wrong.code, kExitUsage) << wrong.err;
}

}  // namespace
}  // namespace sortie::app
