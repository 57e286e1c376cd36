// `sortie run` input handling: every bad input is refused with its location and exit 2 (or 1 for
// errors in the mission) before anything flies or is written.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "app/trials/trial_database.h"
#include "tests/app/database_test_support.h"

namespace sortie::app {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int code;
  std::string out;
  std::string err;
};

// `sortie COMMAND ARGS...` through Main.
CliResult RunSortie(const std::string& command, std::vector<std::string> args) {
  args.insert(args.begin(), {"sortie", command});
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int code = Main(static_cast<int>(argv.size()), argv.data(), out, err);
  return {code, out.str(), err.str()};
}

CliResult RunCli(std::vector<std::string> args) { return RunSortie("run", std::move(args)); }

class RunCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sortie_run_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  std::string Db() const { return (dir_ / "trials.db").string(); }
  fs::path dir_;
};

const std::string kMission = std::string(SORTIE_SOURCE_DIR) + "/missions/pick_place.mission";

TEST_F(RunCommandTest, MissingMissionFileIsAnInputErrorAndWritesNoDatabase) {
  const CliResult r = RunCli({(dir_ / "nope.mission").string(), "--db", Db()});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("nope.mission: cannot read the mission file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Db()));
}

TEST_F(RunCommandTest, MissionWithErrorsIsBadInputExitingTwoWithItsDiagnostics) {
  const std::string mission =
      Write("bad.mission", "mission bad\nrobot uav\ninitial Nowhere\nstate A\n");
  const CliResult r = RunCli({mission, "--db", Db()});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("bad.mission:3:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Db()));
}

TEST_F(RunCommandTest, UnknownFaultIsRefusedWithFileAndKey) {
  const std::string faults = Write("faults.toml", "[faults.teleporter]\nprobability = 1.0\n");
  const CliResult r = RunCli({kMission, "--faults", faults, "--db", Db()});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("faults.toml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("teleporter"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Db()));
}

TEST_F(RunCommandTest, BrokenWorldFileIsRefusedWithItsLocation) {
  const std::string world = Write("world.toml", "name = \"w\"\n[room]\nmin = [0, 0]\n");
  const CliResult r = RunCli({kMission, "--world", world, "--db", Db()});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("world.toml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("room.min"), std::string::npos) << r.err;
}

TEST_F(RunCommandTest, BadJobsAndTrialsAreUsageErrors) {
  EXPECT_EQ(RunCli({kMission, "--jobs", "-1", "--db", Db()}).code, kExitUsage);
  EXPECT_EQ(RunCli({kMission, "--jobs", "65", "--db", Db()}).code, kExitUsage);
  EXPECT_EQ(RunCli({kMission, "--trials", "0", "--db", Db()}).code, kExitUsage);
  EXPECT_EQ(RunCli({kMission, "--engine", "warp", "--db", Db()}).code, kExitUsage);
  const CliResult controller = RunCli({kMission, "--controller", "pid", "--db", Db()});
  EXPECT_EQ(controller.code, kExitUsage);
  EXPECT_NE(
      controller.err.find("--controller must be acceleration, mpc or mpc_manipulator, got 'pid'"),
      std::string::npos)
      << controller.err;
  EXPECT_FALSE(fs::exists(Db()));
}

TEST_F(RunCommandTest, TheMpcFliesWhenAskedAndTheCampaignRecordsIt) {
  // Two seconds after take-off: long enough for the MPC to fly the climb-out references.
  const CliResult r = RunCli({kMission, "--controller", "mpc", "--max-time", "8", "--db", Db()});
  EXPECT_EQ(r.code, kExitFailure) << r.out << r.err;  // a trial cut short is not a success
  EXPECT_NE(r.out.find("trackers         mpc "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("acceleration"), std::string::npos) << r.out;
  // Issue 16: the solve counts the run printed are the ones the campaign stored (schema 3).
  std::smatch printed;
  ASSERT_TRUE(std::regex_search(
      r.out, printed,
      std::regex(R"(mpc (\d+) periods, (\d+) solves \((\d+) converged, (\d+) failed\))")))
      << r.out;
  const std::int64_t periods = std::stoll(printed[1]), solves = std::stoll(printed[2]),
                     converged = std::stoll(printed[3]), failed = std::stoll(printed[4]);
  EXPECT_GT(solves, 0);
  EXPECT_GT(converged, 0);
  {
    TrialDatabase::Options options;
    options.mode = TrialDatabase::Mode::kReadOnly;
    const TrialDatabase database(Db(), options);
    EXPECT_EQ(database.ReadCampaign(1).controller, "mpc");
    const std::vector<TrackerUsage> stored = database.TrackerUsages(1);
    ASSERT_EQ(stored.size(), 1u);
    EXPECT_EQ(stored[0].mpc_periods, periods);
    EXPECT_EQ(stored[0].mpc_solves, solves);
    EXPECT_EQ(stored[0].mpc_converged_solves, converged);
    EXPECT_EQ(stored[0].mpc_failed_solves, failed);
    EXPECT_EQ(stored[0].acceleration_periods, 0);
    EXPECT_EQ(database.ReadTrial(1, 0)->result.trackers, stored[0]);
  }
  const CliResult mpc_stats = RunSortie("stats", {Db()});
  EXPECT_EQ(mpc_stats.code, kExitOk) << mpc_stats.err;
  EXPECT_NE(mpc_stats.out.find("MPC solves: " + std::to_string(solves) +
                               ", converged within the tick: " + std::to_string(converged) + " ("),
            std::string::npos)
      << mpc_stats.out;
  EXPECT_NE(mpc_stats.out.find("failed: " + std::to_string(failed) + "\n"), std::string::npos)
      << mpc_stats.out;
  const CliResult json = RunSortie("stats", {Db(), "--format", "json"});
  EXPECT_NE(json.out.find("\"mpc_solves\": " + std::to_string(solves) +
                          ", \"mpc_converged_solves\": " + std::to_string(converged) +
                          ", \"mpc_failed_solves\": " + std::to_string(failed)),
            std::string::npos)
      << json.out;

  // Resuming it with the other tracker would mix two controllers in one campaign.
  const CliResult resume =
      RunCli({kMission, "--resume", "1", "--controller", "acceleration", "--db", Db()});
  EXPECT_EQ(resume.code, kExitUsage);
  EXPECT_NE(resume.err.find("was run with controller 'mpc'"), std::string::npos) << resume.err;

  // The Figure 6.10 comparison: the same seed with the acceleration controller, side by side.
  EXPECT_EQ(RunCli({kMission, "--max-time", "8", "--db", Db()}).code, kExitFailure);
  const CliResult stats = RunSortie("stats", {Db(), "--campaign", "1", "--compare", "2"});
  EXPECT_EQ(stats.code, kExitOk) << stats.err;
  EXPECT_NE(stats.out.find("campaign 1 (mpc)   campaign 2 (acceleration)"), std::string::npos)
      << stats.out;
  EXPECT_NE(stats.out.find("MAE z over the flight"), std::string::npos) << stats.out;
  EXPECT_NE(stats.out.find("MAE z while picking"), std::string::npos) << stats.out;
  // Each tracker's integral action is reported as the addition to the thesis it is.
  EXPECT_NE(stats.out.find("acceleration  (6.1)-(6.6) + integral action"), std::string::npos)
      << stats.out;
  EXPECT_NE(stats.out.find("mpc           MPC of §6.3.2"), std::string::npos) << stats.out;
  // One solve-count line, the MPC campaign's; the acceleration campaign solved nothing.
  const std::size_t line = stats.out.find("MPC solves: ");
  ASSERT_NE(line, std::string::npos) << stats.out;
  EXPECT_EQ(stats.out.find("MPC solves: ", line + 1), std::string::npos) << stats.out;
  EXPECT_NE(stats.out.find("trackers flew: acceleration 0 periods, mpc " + std::to_string(periods)),
            std::string::npos)
      << stats.out;
}

TEST_F(RunCommandTest, UnreadableEventScriptIsAnInputError) {
  const CliResult r = RunCli({kMission, "--events", (dir_ / "none.events").string(), "--db", Db()});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("none.events"), std::string::npos) << r.err;
}

// An `--events` script is checked against the mission when it is read, as an `operator` section
// is: a state the mission does not have used to be accepted and never fire, an undeclared event to
// be refused only when due (and, without a mission argument, in every trial of the 101-trial
// default campaign, exit 1). Each problem is reported as FILE:LINE: CODE, exit 2, before any
// trial runs or anything is written.
TEST_F(RunCommandTest,
       AnEventScriptTheMissionCannotPlayIsRefusedWithFileLineAndCodeBeforeAnyTrial) {
  const std::string state = Write("state.events", "# the operator\non enter Nowhere Takeoff\n");
  const CliResult unknown_state = RunCli({kMission, "--events", state, "--db", Db()});
  EXPECT_EQ(unknown_state.code, kExitUsage) << unknown_state.out << unknown_state.err;
  EXPECT_NE(unknown_state.err.find(state + ":2: E010 unknown state 'Nowhere'"), std::string::npos)
      << unknown_state.err;
  EXPECT_FALSE(fs::exists(Db()));

  const std::string event =
      Write("event.events", "at 0.5 s Takeoff\nat 1 s NoSuchEvent\nat 2 s PackageFound(id: 1 m)\n");
  const CliResult unknown_event = RunCli({kMission, "--events", event, "--db", Db()});
  EXPECT_EQ(unknown_event.code, kExitUsage) << unknown_event.out << unknown_event.err;
  EXPECT_NE(unknown_event.err.find(event + ":2: E011 unknown event 'NoSuchEvent'"),
            std::string::npos)
      << unknown_event.err;
  EXPECT_NE(unknown_event.err.find(event + ":3: E043 "), std::string::npos) << unknown_event.err;
  EXPECT_EQ(unknown_event.out.find("trial"), std::string::npos) << unknown_event.out;
  EXPECT_FALSE(fs::exists(Db()));

  // The default campaign (no mission argument; its files found under SORTIE_HOME) is refused the
  // same way, before its first trial.
  const char* home = std::getenv("SORTIE_HOME");
  const std::optional<std::string> old_home =
      home ? std::optional<std::string>(home) : std::nullopt;
  ::setenv("SORTIE_HOME", SORTIE_SOURCE_DIR, 1);
  const CliResult campaign = RunCli({"--events", event, "--db", Db()});
  if (old_home) {
    ::setenv("SORTIE_HOME", old_home->c_str(), 1);
  } else {
    ::unsetenv("SORTIE_HOME");
  }
  EXPECT_EQ(campaign.code, kExitUsage) << campaign.out << campaign.err;
  EXPECT_NE(campaign.err.find(event + ":2: E011"), std::string::npos) << campaign.err;
  EXPECT_FALSE(fs::exists(Db()));

  // On hardware too, before the vehicle is looked for (nothing listens on this port).
  const std::string robot =
      Write("robot.toml",
            "[autopilot]\ndriver = \"mavlink:udp://127.0.0.1:0\"\nconnect_timeout_s = 1\n"
            "[geofence]\nmin = [-3.0, -3.0, 0.0]\nmax = [3.0, 3.0, 2.5]\n");
  const std::string hop = std::string(SORTIE_SOURCE_DIR) + "/tests/app/hardware/data/hop.mission";
  const CliResult hardware =
      RunCli({hop, "--hardware", robot, "--events", state, "--db", Db(), "--max-time", "5"});
  EXPECT_EQ(hardware.code, kExitUsage) << hardware.out << hardware.err;
  EXPECT_NE(hardware.err.find(state + ":2: E010 unknown state 'Nowhere'"), std::string::npos)
      << hardware.err;
  EXPECT_FALSE(fs::exists(Db()));

  // A script that fits the mission still runs.
  const std::string good = Write("good.events", "at 0.5 s Takeoff\n");
  const CliResult fits = RunCli({kMission, "--events", good, "--max-time", "2", "--db", Db()});
  EXPECT_NE(fits.code, kExitUsage) << fits.err;
  EXPECT_TRUE(fs::exists(Db()));
}

// A number that is not finite in an event argument (1e999 was read as infinity and posted) is a
// syntax error of the script: FILE:LINE, exit 2, before any trial or database.
TEST_F(RunCommandTest, ANonFiniteEventArgumentIsRefusedWithFileAndLineBeforeAnyTrial) {
  const std::string script =
      Write("huge.events", "at 0.5 s Takeoff\nat 2 s PackageFound(id: 1e999)\n");
  const CliResult r = RunCli({kMission, "--events", script, "--db", Db()});
  EXPECT_EQ(r.code, kExitUsage) << r.out << r.err;
  EXPECT_NE(r.err.find(script + ":2: number '1e999' is out of range (not a finite number)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(Db()));
}

TEST_F(RunCommandTest, ADatabaseThatIsNotSortiesIsRefusedAndLeftUntouched) {
  const std::string db = Write("other.db", "this is not an sqlite file at all\n");
  const CliResult r = RunCli({kMission, "--db", db, "--max-time", "5"});
  EXPECT_EQ(r.code, kExitUsage);
  std::ifstream in(db);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "this is not an sqlite file at all\n");
}

}  // namespace
}  // namespace sortie::app

namespace sortie::app {
namespace {

TEST(RunCommandConsole, BadMonitorAndRealtimeArgumentsAreUsageErrorsBeforeAnythingRuns) {
  const std::string db = (fs::temp_directory_path() / "sortie_run_console_args.db").string();
  fs::remove(db);
  const CliResult port = RunCli({kMission, "--monitor", "70000", "--db", db});
  EXPECT_EQ(port.code, kExitUsage);
  EXPECT_NE(port.err.find("--monitor expects [ADDR:]PORT with ADDR an IP address and PORT in "
                          "0..65535 (0: any free port), got '70000'"),
            std::string::npos)
      << port.err;
  EXPECT_EQ(RunCli({kMission, "--monitor", "localhost:", "--db", db}).code, kExitUsage);
  EXPECT_EQ(RunCli({kMission, "--monitor", "example.org:8765", "--db", db}).code, kExitUsage);
  const CliResult campaign = RunCli({kMission, "--monitor", "0", "--trials", "2", "--db", db});
  EXPECT_EQ(campaign.code, kExitUsage);
  EXPECT_NE(campaign.err.find("--monitor watches a single trial"), std::string::npos)
      << campaign.err;
  const CliResult factor = RunCli({kMission, "--realtime", "0", "--db", db});
  EXPECT_EQ(factor.code, kExitUsage);
  EXPECT_NE(factor.err.find("--realtime FACTOR must be in (0, 1000], got 0"), std::string::npos)
      << factor.err;
  EXPECT_FALSE(fs::exists(db));  // refused before the database is opened
}

// Issue 17: a campaign of a version-1 database (sortie 0.1) recorded its mission's hash but not
// its imports, world, OctoMap, max time or controller configuration by content, so nothing shows
// that a resume would run the same campaign: it is refused, and the file is left as it was (not
// migrated, nothing written beside it).
TEST_F(RunCommandTest, ResumeRefusesAVersion1CampaignAndLeavesTheFileAsItWas) {
  ASSERT_EQ(testing_support::MakeVersion1File(Db(), kMission), "");
  const std::string before = testing_support::FileBytes(Db());
  const CliResult r = RunCli({"--resume", "--db", Db()});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("campaign 1 of " + Db() +
                       " was created by sortie 0.1.0 in a version-1 database, so it did not "
                       "record its inputs by content"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("sortie stats " + Db() + " --campaign 1"), std::string::npos) << r.err;
  EXPECT_EQ(testing_support::FileBytes(Db()), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
  TrialDatabase::Options read_only;
  read_only.mode = TrialDatabase::Mode::kReadOnly;
  EXPECT_EQ(TrialDatabase(Db(), read_only).schema_version(), 1);
}

}  // namespace
}  // namespace sortie::app
