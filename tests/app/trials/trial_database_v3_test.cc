// Schema 3 of the trial database (issue 16): each trial's tracker usage (control periods per
// trajectory tracker, the MPC's solves and how they ended) in the table tracker_usage, round trip,
// constraints, and a version-2 file that opens read-only as it is and is migrated in place for
// writing.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "app/trials/trial_database.h"
#include "tests/app/database_test_support.h"

namespace sortie::app {
namespace {

using testing_support::FileBytes;
using testing_support::NewFileSchemaState;
using testing_support::SchemaState;
using testing_support::Sql;
using testing_support::TempDirectory;
using testing_support::TestCampaignSpec;

TrackerUsage MpcUsage(std::int64_t solves, std::int64_t converged, std::int64_t failed) {
  TrackerUsage u;
  u.acceleration_periods = 17;
  u.mpc_periods = solves;
  u.mpc_solves = solves;
  u.mpc_converged_solves = converged;
  u.mpc_failed_solves = failed;
  u.excluded_tracking_periods = 4;
  return u;
}

TrialResult ResultWith(const TrackerUsage& usage) {
  TrialResult result;
  result.outcome = TrialOutcome::kSuccess;
  result.trackers = usage;
  return result;
}

// A version-2 file as the sortie before schema 3 made it: a new file's schema without
// tracker_usage (version 3 only added that table), stamped 2, with one campaign and one trial.
void MakeVersion2File(const std::filesystem::path& path) {
  {
    TrialDatabase database(path);
    const std::int64_t id = database.CreateCampaign(TestCampaignSpec(2, 30));
    database.WriteTrial(id, 0, 30, ResultWith({}));
  }
  ASSERT_EQ(Sql(path,
                "DROP TABLE tracker_usage; UPDATE meta SET value = '2' WHERE key = "
                "'schema_version'; PRAGMA user_version = 2; PRAGMA wal_checkpoint(TRUNCATE);"),
            "0|0|0\n");
  ASSERT_EQ(Sql(path, "PRAGMA user_version"), "2\n");
}

TEST(TrialDatabaseVersion3, TrackerUsageRoundTripsPerTrial) {
  TempDirectory dir("v3_round_trip");
  TrialDatabase database(dir / "sortie.db");
  const std::int64_t id = database.CreateCampaign(TestCampaignSpec(3, 1));
  const TrackerUsage first = MpcUsage(18254, 18200, 2), second = MpcUsage(900, 0, 0);
  database.WriteTrial(id, 0, 1, ResultWith(first));
  database.WriteTrial(id, 2, 3, ResultWith(second));  // trial 1 not written
  EXPECT_EQ(database.TrackerUsages(id), (std::vector<TrackerUsage>{first, second}));
  EXPECT_EQ(database.ReadTrial(id, 0)->result.trackers, first);
  EXPECT_EQ(database.ReadTrial(id, 2)->result.trackers, second);
  // An acceleration-only trial stores its zeros as a row too.
  TrackerUsage acceleration;
  acceleration.acceleration_periods = 28000;
  database.WriteTrial(id, 1, 2, ResultWith(acceleration));
  EXPECT_EQ(database.TrackerUsages(id).size(), 3u);
  EXPECT_EQ(database.TrackerUsages(id)[1], acceleration);
}

TEST(TrialDatabaseVersion3, MoreConvergedOrFailedSolvesThanSolvesAreRefusedWithTheWholeTrial) {
  TempDirectory dir("v3_check");
  TrialDatabase database(dir / "sortie.db");
  const std::int64_t id = database.CreateCampaign(TestCampaignSpec(1, 1));
  EXPECT_THROW(database.WriteTrial(id, 0, 1, ResultWith(MpcUsage(10, 11, 0))), TrialDatabaseError);
  EXPECT_THROW(database.WriteTrial(id, 0, 1, ResultWith(MpcUsage(10, 0, 11))), TrialDatabaseError);
  EXPECT_TRUE(database.FinishedTrials(id).empty()) << "nothing of a refused trial stays";
  EXPECT_TRUE(database.TrackerUsages(id).empty());
  database.WriteTrial(id, 0, 1, ResultWith(MpcUsage(10, 10, 0)));  // the statements still work
  EXPECT_EQ(database.TrackerUsages(id).size(), 1u);
}

TEST(TrialDatabaseVersion2, OpensReadOnlyAsItIsAndSaysItLacksTheSolveCounts) {
  TempDirectory dir("v2_read");
  const auto path = dir / "old.db";
  MakeVersion2File(path);
  const std::string before = FileBytes(path);
  {
    TrialDatabase database(path, {.mode = TrialDatabase::Mode::kReadOnly});
    EXPECT_EQ(database.schema_version(), 2);
    const std::vector<std::string> missing = database.MissingFeatures();
    ASSERT_EQ(missing.size(), 1u);
    EXPECT_NE(missing[0].find("MPC's solve counts"), std::string::npos) << missing[0];
    EXPECT_TRUE(database.TrackerUsages(1).empty());
    const auto trial = database.ReadTrial(1, 0);
    ASSERT_TRUE(trial.has_value());
    EXPECT_EQ(trial->result.trackers, TrackerUsage{});
  }
  EXPECT_EQ(FileBytes(path), before) << "read-only must not write";
}

TEST(TrialDatabaseVersion2, IsMigratedInPlaceForWritingAndItsCampaignGoesOn) {
  TempDirectory dir("v2_migrate");
  const auto path = dir / "old.db";
  MakeVersion2File(path);
  {
    TrialDatabase database(path);
    EXPECT_EQ(database.schema_version(), 3);
    EXPECT_TRUE(database.MissingFeatures().empty());
    EXPECT_TRUE(database.TrackerUsages(1).empty()) << "the old trial recorded no usage";
    const TrackerUsage usage = MpcUsage(500, 480, 1);
    database.WriteTrial(1, 1, 31, ResultWith(usage));  // the old campaign is resumed
    EXPECT_EQ(database.FinishedTrials(1), (std::vector<int>{0, 1}));
    EXPECT_EQ(database.TrackerUsages(1), (std::vector<TrackerUsage>{usage}));
  }
  EXPECT_EQ(Sql(path, "PRAGMA user_version"), "3\n");
  EXPECT_EQ(SchemaState(path), NewFileSchemaState(dir / "new.db"));
}

}  // namespace
}  // namespace sortie::app
