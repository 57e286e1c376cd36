#include "app/stats/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "app/cli/commands.h"
#include "app/stats/svg_plot.h"
#include "tests/app/database_test_support.h"

namespace sortie::app {
namespace {

using testing_support::FileBytes;
using testing_support::Sql;
using testing_support::TempDirectory;
using testing_support::TestCampaignSpec;

// A database written by hand in SQL, the way a user could: campaign 1 has five trials with known
// answers; campaign 2 (another controller) has two.
//   trial 0: success, picked at 6.5 s, placed at 31 s
//   trial 1: success, picked at 11.5 s, placed at 35 s
//   trial 2: gripper_failed_to_hold, picked at 25 s, never placed
//   trial 3: camera_stopped, three attempts, never held
//   trial 4: camera_stopped before any pick (no picks row, no tracking)
// MAE x of the four tracked trials: 0.01, 0.02, 0.03, 0.04 m -> mean 0.025 m.
void BuildKnownDatabase(const std::filesystem::path& path) {
  {
    TrialDatabase database(path);
    database.CreateCampaign(TestCampaignSpec(5, 1000));
    CampaignSpec mpc = TestCampaignSpec(2, 2000);
    mpc.controller = "mpc";
    database.CreateCampaign(mpc);
  }
  const std::string result = Sql(path, R"sql(
    INSERT INTO trials VALUES
      (1, 0, 1000, 'success', NULL, NULL, 1, 1, 40.0, 2.0),
      (1, 1, 1001, 'success', NULL, NULL, 1, 1, 44.0, 2.0),
      (1, 2, 1002, 'failure', 'gripper_failed_to_hold', 'dropped in transit', 0, 1, 30.0, 2.0),
      (1, 3, 1003, 'failure', 'camera_stopped', NULL, 0, 1, 50.0, 2.0),
      (1, 4, 1004, 'failure', 'camera_stopped', NULL, 0, 1, 5.0, 2.0),
      (2, 0, 2000, 'success', NULL, NULL, 1, 1, 42.0, 2.0),
      (2, 1, 2001, 'failure', 'controller_failed', NULL, 0, 1, 20.0, 2.0);
    INSERT INTO picks VALUES
      (1, 0, 0, 3, 'shelf_a', 1, 6.5, 31.0, 1),
      (1, 1, 0, 4, 'shelf_b', 2, 11.5, 35.0, 1),
      (1, 2, 0, 5, 'shelf_a', 1, 25.0, NULL, 0),
      (1, 3, 0, 6, 'shelf_b', 3, NULL, NULL, 0),
      (2, 0, 0, 3, 'shelf_a', 1, 8.0, 33.0, 1),
      (2, 1, 0, 4, 'shelf_b', 1, 9.0, NULL, 0);
    INSERT INTO tracking VALUES
      (1, 0, 0.01, 0.02, 0.01, 0.03, 0.01, 0.01, 0.01, 0.03, 100),
      (1, 1, 0.02, 0.02, 0.01, 0.03, 0.01, 0.01, 0.01, 0.03, 100),
      (1, 2, 0.03, 0.02, 0.01, 0.03, 0.01, 0.01, 0.01, 0.03, 100),
      (1, 3, 0.04, 0.02, 0.01, 0.03, 0.01, 0.01, 0.01, 0.05, 100),
      (2, 0, 0.05, 0.05, 0.02, 0.04, 0.02, 0.02, 0.02, 0.07, 100);
    INSERT INTO picking_tracking VALUES
      (1, 0, 0.02, 0.01, 0.005, 0.02, 0.01, 0.01, 0.01, 0.02, 40),
      (1, 1, 0.04, 0.01, 0.005, 0.04, 0.01, 0.01, 0.01, 0.04, 40);
  )sql");
  ASSERT_EQ(result, "");
}

// BuildKnownDatabase's file: sortie.db in a fresh temporary directory `name`, removed with it.
class KnownDatabase {
 public:
  explicit KnownDatabase(const std::string& name) : dir_(name), path_(dir_ / "sortie.db") {
    BuildKnownDatabase(path_);
  }
  const std::filesystem::path& path() const { return path_; }
  // A file beside the database.
  std::filesystem::path operator/(const std::string& name) const { return dir_ / name; }
  // The database opened read-only, as `sortie stats` opens it.
  TrialDatabase Open() const {
    return TrialDatabase(path_, {.mode = TrialDatabase::Mode::kReadOnly});
  }

 private:
  TempDirectory dir_;
  std::filesystem::path path_;
};

TEST(Statistics, KnownDatabaseGivesTable63AndTable64) {
  const KnownDatabase known("known");
  const TrialDatabase database = known.Open();
  const CampaignStatistics s = ComputeStatistics(database, 1);

  EXPECT_EQ(s.counts.trials, 5);
  EXPECT_EQ(s.counts.successes, 2);
  EXPECT_EQ(s.counts.packages_total, 5);
  EXPECT_EQ(s.counts.packages_picked, 3);
  EXPECT_EQ(s.counts.packages_placed, 2);
  EXPECT_DOUBLE_EQ(*s.pick_success_rate, 0.6);
  EXPECT_DOUBLE_EQ(*s.overall_success_rate, 0.4);
  ASSERT_TRUE(s.pick_time.has_value());
  EXPECT_EQ(s.pick_time->count, 3);
  EXPECT_DOUBLE_EQ(s.pick_time->min, 6.5);
  EXPECT_DOUBLE_EQ(s.pick_time->mean, 43.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.pick_time->max, 25.0);
  EXPECT_EQ(s.pick_times, (std::vector<double>{6.5, 11.5, 25.0}));
  EXPECT_EQ(s.total_times, (std::vector<double>{31.0, 35.0}));
  EXPECT_DOUBLE_EQ(s.total_time->mean, 33.0);

  EXPECT_EQ(s.tracked_trials, 4);
  ASSERT_EQ(s.errors.size(), 7u);
  EXPECT_EQ(s.errors[0].axis, "x");
  EXPECT_EQ(s.errors[0].unit, "m");
  EXPECT_DOUBLE_EQ(s.errors[0].mean, 0.025);
  EXPECT_DOUBLE_EQ(s.errors[1].mean, 0.02);
  EXPECT_DOUBLE_EQ(s.errors[2].mean, 0.01);
  EXPECT_EQ(s.errors[3].axis, "yaw");
  EXPECT_DOUBLE_EQ(s.errors[3].mean, 0.03);
  // A constant axis has a zero-width interval; a varying one brackets its mean.
  EXPECT_DOUBLE_EQ(s.errors[1].interval95.low, 0.02);
  EXPECT_DOUBLE_EQ(s.errors[1].interval95.high, 0.02);
  EXPECT_LT(s.errors[0].interval95.low, 0.025);
  EXPECT_GT(s.errors[0].interval95.high, 0.025);
  EXPECT_GE(s.errors[0].interval95.low, 0.01);
  EXPECT_LE(s.errors[0].interval95.high, 0.04);
  EXPECT_DOUBLE_EQ(*s.rms_position, 0.035);

  EXPECT_EQ(s.failure_modes,
            (std::vector<FailureModeCount>{{"camera_stopped", 2}, {"gripper_failed_to_hold", 1}}));
}

TEST(Statistics, ViewsGiveTheSameAnswersToSqlUsers) {
  const KnownDatabase known("views");
  const std::filesystem::path& path = known.path();
  EXPECT_EQ(Sql(path,
                "SELECT trials, successes, success_rate, packages_picked, packages_total, "
                "pick_success_rate FROM campaign_summary WHERE campaign_id = 1"),
            "5|2|0.4|3|5|0.6\n");
  EXPECT_EQ(Sql(path,
                "SELECT failure_mode, failures FROM failure_modes WHERE campaign_id = 1 "
                "ORDER BY failures DESC"),
            "camera_stopped|2\ngripper_failed_to_hold|1\n");
  EXPECT_EQ(Sql(path,
                "SELECT min(pick_time), max(pick_time), count(*) FROM pick_times "
                "WHERE campaign_id = 1"),
            "6.5|25.0|3\n");
  EXPECT_EQ(Sql(path, "SELECT trials, round(mae_x, 4) FROM tracking_summary WHERE campaign_id = 1"),
            "4|0.025\n");
}

// A database edited by hand with more picked packages than packages (campaign 2: two packages,
// now three pick rows held) is refused with an error naming the campaign, not an abort.
TEST(Statistics, MorePicksThanPackagesIsAnInconsistentDatabaseError) {
  const KnownDatabase known("inconsistent");
  ASSERT_EQ(
      Sql(known.path(), "INSERT INTO picks VALUES (2, 1, 1, 5, 'shelf_a', 1, 12.0, NULL, 0);"), "");
  const TrialDatabase database = known.Open();
  EXPECT_NO_THROW(ComputeStatistics(database, 1));
  try {
    ComputeStatistics(database, 2);
    FAIL() << "an inconsistent campaign was accepted";
  } catch (const TrialDatabaseError& error) {
    EXPECT_NE(std::string(error.what()).find("campaign 2 is inconsistent: 3 packages picked of 2"),
              std::string::npos)
        << error.what();
  }
}

TEST(Statistics, BootstrapIntervalIsDeterministicAndExactForTwoPoints) {
  // Resampling {0, 1} gives means 0, 0.5, 1 with probability 1/4, 1/2, 1/4: the 2.5 % and
  // 97.5 % quantiles of 2000 resamples are exactly 0 and 1.
  EXPECT_EQ(BootstrapMeanInterval({0.0, 1.0}, 2000, 1), (ConfidenceInterval{0.0, 1.0}));
  const std::vector<double> samples = {0.021, 0.018, 0.030, 0.025, 0.019, 0.022, 0.027};
  const ConfidenceInterval a = BootstrapMeanInterval(samples, 2000, 42);
  EXPECT_EQ(a, BootstrapMeanInterval(samples, 2000, 42));
  EXPECT_NE(a, BootstrapMeanInterval(samples, 2000, 43));
  EXPECT_LT(a.low, 0.0231);
  EXPECT_GT(a.high, 0.0231);
  EXPECT_EQ(BootstrapMeanInterval({0.5}, 2000, 1), (ConfidenceInterval{0.5, 0.5}));
  EXPECT_EQ(BootstrapMeanInterval({}, 2000, 1), (ConfidenceInterval{0.0, 0.0}));
}

TEST(Statistics, TableShowsThesisUnitsAndBothTables) {
  const KnownDatabase known("table");
  const TrialDatabase database = known.Open();
  std::ostringstream out;
  WriteStatistics(out, {ComputeStatistics(database, 1)}, StatisticsFormat::kTable);
  const std::string text = out.str();
  for (const char* expected :
       {"Campaign 1: pick_place on worlds/warehouse.toml, controller acceleration",
        "5/5 trials, seeds 1000..1004", "Pick success rate                    3/5 (60.0%)",
        "Overall success rate                 2/5 (40.0%)",
        "Min pick time                        6.5 s", "Mean pick time                       14.3 s",
        "Max pick time                        25.0 s",
        "Packages placed in their slot        2/5 (40.0%)",
        // Table 6.3's phase (2 trials picked) beside the whole flight (4 tracked trials).
        "MAE x while picking                  3.00 cm [2.00, 4.00]",
        "MAE yaw while picking                0.030 rad [0.020, 0.040]",
        "RMS position error while picking     3.00 cm",
        "MAE x over the flight                2.50 cm [1.50, 3.50]",
        "MAE yaw over the flight              0.030 rad [0.030, 0.030]",
        "camera_stopped           Camera stops responding due to driver errors   2",
        "gripper_failed_to_hold   Gripper failed to hold onto object             1",
        "total                                                                   3"}) {
    EXPECT_NE(text.find(expected), std::string::npos) << expected << "\n" << text;
  }
}

TEST(Statistics, JsonAndCsvUseSiUnits) {
  const KnownDatabase known("json");
  const TrialDatabase database = known.Open();
  const std::vector<CampaignStatistics> both = {ComputeStatistics(database, 1),
                                                ComputeStatistics(database, 2)};
  std::ostringstream json;
  WriteStatistics(json, both, StatisticsFormat::kJson);
  for (const char* expected :
       {"\"id\": 1", "\"id\": 2", "\"pick_success_rate\": 0.6", "\"overall_success_rate\": 0.4",
        "\"pick_time_s\": {\"count\": 3, \"min\": 6.5,", "\"max\": 25.0}",
        "\"x\": {\"mean\": 0.025,",
        "{\"mode\": \"camera_stopped\", \"description\": \"Camera stops responding due to driver "
        "errors\", \"failures\": 2}",
        "{\"mode\": \"controller_failed\""}) {
    EXPECT_NE(json.str().find(expected), std::string::npos) << expected << "\n" << json.str();
  }
  std::ostringstream csv;
  WriteStatistics(csv, both, StatisticsFormat::kCsv);
  for (const char* expected :
       {"metric,unit,campaign_1,campaign_2\n", "trials,,5,2\n", "pick_success_rate,,0.6,1.0\n",
        "overall_success_rate,,0.4,0.5\n", "min_pick_time,s,6.5,8.0\n", "mae_x,m,0.025,0.05\n",
        "failures:camera_stopped,,2,0\n", "failures:controller_failed,,0,1\n"}) {
    EXPECT_NE(csv.str().find(expected), std::string::npos) << expected << "\n" << csv.str();
  }
}

// Issue 16: the MPC's solves summed over the trials (schema 3's tracker_usage), with the fraction
// that converged within the tick, in the table, JSON and CSV; an acceleration campaign has none.
TEST(Statistics, MpcSolvesAreSummedOverTrialsWithTheConvergedFraction) {
  const KnownDatabase known("mpc_solves");
  const std::filesystem::path& path = known.path();
  ASSERT_EQ(Sql(path, R"sql(
    INSERT INTO tracker_usage VALUES
      (1, 0, 28000, 0, 0, 0, 0, 3),
      (1, 1, 27000, 0, 0, 0, 0, 0),
      (2, 0, 10, 4000, 4000, 3990, 0, 0),
      (2, 1, 0, 1000, 1000, 900, 5, 12);
  )sql"),
            "");
  const TrialDatabase database = known.Open();
  const CampaignStatistics acceleration = ComputeStatistics(database, 1);
  const CampaignStatistics mpc = ComputeStatistics(database, 2);
  EXPECT_EQ(acceleration.tracker_usage_trials, 2);
  EXPECT_EQ(acceleration.tracker_usage.acceleration_periods, 55000);
  EXPECT_FALSE(acceleration.mpc_converged_fraction.has_value());
  EXPECT_EQ(MpcSolvesLine(acceleration), "");
  EXPECT_EQ(mpc.tracker_usage_trials, 2);
  EXPECT_EQ(mpc.tracker_usage.mpc_solves, 5000);
  EXPECT_EQ(mpc.tracker_usage.mpc_converged_solves, 4890);
  EXPECT_EQ(mpc.tracker_usage.mpc_failed_solves, 5);
  EXPECT_EQ(mpc.tracker_usage.excluded_tracking_periods, 12);
  EXPECT_DOUBLE_EQ(*mpc.mpc_converged_fraction, 0.978);
  EXPECT_EQ(MpcSolvesLine(mpc),
            "MPC solves: 5000, converged within the tick: 4890 (97.8 %), failed: 5");

  std::ostringstream table, json, csv;
  WriteStatistics(table, {acceleration, mpc}, StatisticsFormat::kTable);
  EXPECT_NE(table.str().find("  trackers flew: acceleration 10 periods, mpc 5000 periods\n  MPC "
                             "solves: 5000, converged within the tick: 4890 (97.8 %)"),
            std::string::npos)
      << table.str();
  EXPECT_NE(table.str().find("trackers flew: acceleration 55000 periods, mpc 0 periods\n"),
            std::string::npos)
      << table.str();
  WriteStatistics(json, {mpc}, StatisticsFormat::kJson);
  EXPECT_NE(json.str().find("\"tracker_usage_trials\": 2, \"acceleration_periods\": 10, "
                            "\"mpc_periods\": 5000, \"mpc_solves\": 5000, "
                            "\"mpc_converged_solves\": 4890, \"mpc_failed_solves\": 5, "
                            "\"mpc_converged_fraction\": 0.978"),
            std::string::npos)
      << json.str();
  WriteStatistics(csv, {acceleration, mpc}, StatisticsFormat::kCsvMetrics);
  EXPECT_NE(csv.str().find("mpc_solves,,0,5000\nmpc_converged_solves,,0,4890\n"
                           "mpc_failed_solves,,0,5\nmpc_converged_fraction,,,0.978\n"),
            std::string::npos)
      << csv.str();

  // A campaign part of whose trials predate schema 3 says over how many trials it counted.
  ASSERT_EQ(Sql(path, "DELETE FROM tracker_usage WHERE campaign_id = 2 AND trial_index = 1"), "");
  const TrialDatabase again = known.Open();
  EXPECT_EQ(MpcSolvesLine(ComputeStatistics(again, 2)),
            "MPC solves: 4000, converged within the tick: 3990 (99.8 %), failed: 0 (1 of 2 "
            "trials recorded them)");
}

TEST(SvgPlot, HistogramBinsAreHalfOpenWithTheMaximumInTheLastBin) {
  const Histogram h = MakeHistogram({0.0, 0.5, 1.0, 1.99, 2.0, 3.0, 3.5, -1.0}, 0.0, 1.0, 3);
  EXPECT_EQ(h.counts, (std::vector<int>{2, 2, 2}));
  EXPECT_EQ(NiceStep(10.0, 5), 2.0);
  EXPECT_EQ(NiceStep(25.0, 12), 5.0);
  EXPECT_DOUBLE_EQ(NiceStep(0.37, 5), 0.1);
}

int CountOf(const std::string& text, const std::string& what) {
  int count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++count;
  }
  return count;
}

TEST(SvgPlot, FiguresHaveABarPerAxisAndPerOccupiedBin) {
  const KnownDatabase known("svg");
  const TrialDatabase database = known.Open();
  const std::vector<CampaignStatistics> one = {ComputeStatistics(database, 1)};
  const std::vector<CampaignStatistics> two = {one[0], ComputeStatistics(database, 2)};

  const std::string errors = TrackingErrorSvg(one);
  EXPECT_EQ(errors.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_TRUE(errors.ends_with("</svg>\n"));
  EXPECT_EQ(CountOf(errors, "class=\"bar\""), 7);
  EXPECT_EQ(CountOf(TrackingErrorSvg(two), "class=\"bar\""), 14);
  EXPECT_EQ(errors, TrackingErrorSvg(one));
  EXPECT_NE(errors.find("Figure 6.10"), std::string::npos);

  // Pick times 6.5, 11.5, 25 (bins of 2 s from 6: three occupied), totals 31, 35 (two).
  const std::string times = PickTimeHistogramSvg(one);
  EXPECT_EQ(CountOf(times, "class=\"bar\""), 5);
  EXPECT_NE(times.find("Figure 6.11"), std::string::npos);
  EXPECT_NE(times.find("campaign 1 (acceleration) (n=3)"), std::string::npos);
}

struct CliResult {
  int code;
  std::string out;
  std::string err;
};

// `sortie stats ARGS...`
CliResult RunCli(std::vector<std::string> args) {
  EXPECT_EQ(args.front(), "stats");
  args.erase(args.begin());
  std::ostringstream out, err;
  const int code = StatsCommand(CommandContext{args, out, err});
  return {code, out.str(), err.str()};
}

TEST(StatsCommand, DefaultsToTheLatestCampaignAndComparesOnRequest) {
  const KnownDatabase known("cli");
  const std::filesystem::path& path = known.path();
  const std::string bytes = FileBytes(path);
  const CliResult latest = RunCli({"stats", path.string()});
  EXPECT_EQ(latest.code, kExitOk) << latest.err;
  EXPECT_NE(latest.out.find("Campaign 2:"), std::string::npos) << latest.out;
  EXPECT_EQ(latest.out.find("Campaign 1:"), std::string::npos);

  const CliResult compare = RunCli({"stats", path.string(), "--campaign", "1", "--compare", "2"});
  EXPECT_EQ(compare.code, kExitOk) << compare.err;
  EXPECT_NE(compare.out.find("campaign 1 (acceleration)   campaign 2 (mpc)"), std::string::npos)
      << compare.out;
  EXPECT_EQ(FileBytes(path), bytes);  // stats never writes
}

TEST(StatsCommand, WritesBothFiguresIntoThePlotsDirectory) {
  const KnownDatabase known("plots");
  const CliResult r = RunCli({"stats", known.path().string(), "--format", "json", "--plots",
                              (known / "figures").string()});
  EXPECT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(r.out.rfind("{\"campaigns\": [", 0), 0u);
  EXPECT_TRUE(std::filesystem::exists(known / "figures/figure_6_10_tracking_errors.svg"));
  EXPECT_TRUE(std::filesystem::exists(known / "figures/figure_6_11_pick_times.svg"));
}

TEST(StatsCommand, ListsCampaigns) {
  const KnownDatabase known("list");
  const CliResult r = RunCli({"stats", known.path().string(), "--list"});
  EXPECT_EQ(r.code, kExitOk);
  // Aligned columns (issue 17): ids and counts right-aligned under their headers.
  EXPECT_EQ(r.out.rfind("id  created               trials  mission     world", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("\n 1  "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("   5/5  pick_place  worlds/warehouse.toml  acceleration  "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("   2/2  pick_place  worlds/warehouse.toml  mpc           "),
            std::string::npos)
      << r.out;
}

TEST(StatsCommand, BadInputExitsTwoAndTouchesNothing) {
  const KnownDatabase known("bad");
  const std::filesystem::path& path = known.path();
  const std::string bytes = FileBytes(path);

  CliResult r = RunCli({"stats", path.string(), "--campaign", "9"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("no campaign 9 (campaigns: 1, 2)"), std::string::npos) << r.err;
  r = RunCli({"stats", path.string(), "--compare", "7"});
  EXPECT_EQ(r.code, kExitUsage);
  r = RunCli({"stats", path.string(), "--format", "xml"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("unknown format 'xml'"), std::string::npos);
  EXPECT_EQ(FileBytes(path), bytes);

  const auto text = known / "notes.txt";
  testing_support::WriteBytes(text, "not a database at all, but long enough to be a header.....");
  const std::string text_bytes = FileBytes(text);
  r = RunCli({"stats", text.string()});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("not a sortie trial database"), std::string::npos) << r.err;
  EXPECT_EQ(FileBytes(text), text_bytes);

  r = RunCli({"stats", (known / "absent.db").string()});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_FALSE(std::filesystem::exists(known / "absent.db"));

  const auto empty = known / "empty.db";
  { TrialDatabase database(empty); }
  r = RunCli({"stats", empty.string()});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("no campaigns yet"), std::string::npos) << r.err;
}

// Issue 17: intervals of the success rates, checked against closed forms (k = 0 and k = n) and
// the textbook 5/10 values.
TEST(Statistics, SuccessRateIntervalsMatchClosedFormsAndTextbookValues) {
  const double z2 = 1.959963984540054 * 1.959963984540054;
  EXPECT_EQ(WilsonInterval(0, 10).low, 0.0);
  EXPECT_NEAR(WilsonInterval(0, 10).high, z2 / (10.0 + z2), 1e-12);
  EXPECT_NEAR(WilsonInterval(10, 10).low, 10.0 / (10.0 + z2), 1e-12);
  EXPECT_EQ(ClopperPearsonInterval(0, 10).low, 0.0);
  EXPECT_NEAR(ClopperPearsonInterval(0, 10).high, 1.0 - std::pow(0.025, 0.1), 1e-12);
  EXPECT_NEAR(ClopperPearsonInterval(10, 10).low, std::pow(0.025, 0.1), 1e-12);
  EXPECT_EQ(ClopperPearsonInterval(10, 10).high, 1.0);
  EXPECT_NEAR(WilsonInterval(5, 10).low, 0.2366, 5e-5);
  EXPECT_NEAR(WilsonInterval(5, 10).high, 0.7634, 5e-5);
  EXPECT_NEAR(ClopperPearsonInterval(5, 10).low, 0.1871, 5e-5);
  EXPECT_NEAR(ClopperPearsonInterval(5, 10).high, 0.8129, 5e-5);
  // The exact interval is the wider one; both hold the estimate (Table 6.3's 85/101).
  const ConfidenceInterval wilson = WilsonInterval(85, 101);
  const ConfidenceInterval exact = ClopperPearsonInterval(85, 101);
  EXPECT_LT(exact.low, wilson.low);
  EXPECT_GT(exact.high, wilson.high);
  EXPECT_LT(wilson.low, 85.0 / 101.0);
  EXPECT_GT(wilson.high, 85.0 / 101.0);
}

TEST(Statistics, CampaignsCarryTheirSuccessIntervalsInEveryFormat) {
  const KnownDatabase known("intervals");
  const TrialDatabase database = known.Open();
  const CampaignStatistics one = ComputeStatistics(database, 1);
  ASSERT_TRUE(one.overall_success_wilson && one.overall_success_clopper_pearson);
  EXPECT_EQ(*one.overall_success_wilson, WilsonInterval(2, 5));
  EXPECT_EQ(*one.pick_success_clopper_pearson, ClopperPearsonInterval(3, 5));
  std::ostringstream json, table, csv;
  WriteStatistics(json, {one}, StatisticsFormat::kJson);
  WriteStatistics(table, {one}, StatisticsFormat::kTable);
  WriteStatistics(csv, {one}, StatisticsFormat::kCsvMetrics);
  EXPECT_NE(json.str().find("\"overall_success_ci95\": {\"wilson\": [" +
                            JsonNumber(WilsonInterval(2, 5).low)),
            std::string::npos)
      << json.str();
  EXPECT_NE(table.str().find("95% Clopper-Pearson"), std::string::npos) << table.str();
  EXPECT_NE(csv.str().find("overall_success_wilson95_high,," +
                           JsonNumber(WilsonInterval(2, 5).high) + "\n"),
            std::string::npos)
      << csv.str();
}

TEST(Statistics, WarnsOnFewTrialBootstrapsAndOnComparingDifferentFaults) {
  const KnownDatabase known("warnings");
  const TrialDatabase database = known.Open();
  std::vector<CampaignStatistics> both = {ComputeStatistics(database, 1),
                                          ComputeStatistics(database, 2)};
  std::vector<std::string> warnings = StatisticsWarnings(both);
  ASSERT_EQ(warnings.size(), 2u);  // 4 and 1 tracked trials; same mission, world and faults
  EXPECT_NE(warnings[0].find("rest on 4 trials"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("rest on 1 trial;"), std::string::npos) << warnings[1];
  both[1].campaign.fault_scenario_path = "camera_stops.toml";
  both[1].campaign.fault_scenario_hash = Sha256Hex("camera");
  warnings = StatisticsWarnings(both);
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_NE(warnings[2].find("campaigns 1 and 2 differ in their fault scenario"), std::string::npos)
      << warnings[2];
}

TEST(Statistics, TrialCsvHasOneRowPerTrial) {
  const KnownDatabase known("trial_csv");
  const TrialDatabase database = known.Open();
  std::ostringstream csv;
  WriteTrialCsv(csv, database, {ComputeStatistics(database, 1)});
  const std::string text = csv.str();
  EXPECT_EQ(CountOf(text, "\n"), 1 + 5) << text;
  EXPECT_EQ(text.rfind("campaign,trial,seed,outcome,failure_mode,", 0), 0u) << text;
  EXPECT_NE(text.find("\n1,2,1002,failure,gripper_failed_to_hold,0,1,1,30.0,2.0,0.03,0.02,"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\n1,0,1000,success,,1,1,1,40.0,2.0,0.01,"), std::string::npos) << text;
}

// A hardware trial has no ground truth of where its packages rest (stored as 0 placed while its
// verdict comes from the robot's belief): the placed ratio leaves it out and says so, and the
// trial CSV leaves its placed cell empty, so "2/2 succeeded, 1/2 placed" cannot be read as
// measured.
TEST(Statistics, HardwareTrialsAreLeftOutOfThePlacedRatio) {
  TempDirectory dir("hardware_placed");
  const auto path = dir / "sortie.db";
  {
    TrialDatabase database(path);
    const std::int64_t campaign = database.CreateCampaign(TestCampaignSpec(2, 1));
    TrialResult simulated;
    simulated.outcome = TrialOutcome::kSuccess;
    simulated.packages_placed = 4;
    simulated.packages_total = 4;
    simulated.sim_time = 100.0;
    database.WriteTrial(campaign, 0, 1, simulated);
    TrialResult flown = simulated;
    flown.packages_placed = 0;  // unobservable on hardware (app/hardware/hardware_trial.cc)
    database.WriteTrial(campaign, 1, 2, flown);
    database.MarkHardwareTrial(campaign, 1, {"robot.toml", "[robot]\n", "autopilot mavlink"});
  }
  const TrialDatabase database(path, {.mode = TrialDatabase::Mode::kReadOnly});
  const CampaignStatistics s = ComputeStatistics(database, 1);
  EXPECT_EQ(s.counts.successes, 2);
  EXPECT_EQ(s.placed_observed, 4);
  EXPECT_EQ(s.placed_observed_total, 4);
  ASSERT_TRUE(s.placed_rate);
  EXPECT_DOUBLE_EQ(*s.placed_rate, 1.0);
  EXPECT_EQ(s.hardware_placed_unobserved, 1);
  std::ostringstream table;
  WriteStatistics(table, {s}, StatisticsFormat::kTable);
  EXPECT_NE(table.str().find("hardware trials left out (unobserved)"), std::string::npos)
      << table.str();
  EXPECT_EQ(table.str().find("4/8"), std::string::npos) << table.str();
  std::ostringstream json;
  WriteStatistics(json, {s}, StatisticsFormat::kJson);
  EXPECT_NE(json.str().find("\"hardware_trials_placed_unobserved\": 1"), std::string::npos)
      << json.str();
  std::ostringstream csv;
  WriteTrialCsv(csv, database, {s});
  EXPECT_NE(csv.str().find("\n1,0,1,success,,4,4,"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find("\n1,1,2,success,,,4,"), std::string::npos) << csv.str();
}

}  // namespace
}  // namespace sortie::app
