// `sortie merge` as a function (issue 22): shards of one campaign merge into a database with the
// same rows and statistics as the campaign run whole; inputs that do not belong together, a
// missing or duplicated seed, and an existing output are refused with a message naming the file,
// and leave no output behind. Trials are FakeTrialForTests (deterministic in the seed); the
// real simulator's shards are merged in tests/app/cli/merge_test.sh.
#include "app/trials/campaign_merge.h"

#include <gtest/gtest.h>

#include <sstream>

#include "app/cli/commands.h"
#include "app/stats/statistics.h"
#include "tests/app/database_test_support.h"

namespace sortie::app {
namespace {

using testing_support::DumpDatabase;
using testing_support::FakeTrialForTests;
using testing_support::Sql;
using testing_support::TempDirectory;
using testing_support::TestCampaignSpec;

// Runs `spec` into `path`, or only its `shard`, and returns the database's path.
std::filesystem::path RunInto(const std::filesystem::path& path, const CampaignSpec& spec,
                              std::optional<CampaignShard> shard = std::nullopt) {
  TrialDatabase database(path);
  const std::int64_t id = database.CreateCampaign(spec);
  if (shard) RecordCampaignShard(path, id, *shard);
  CampaignOptions options;
  options.shard = shard;
  options.jobs = 2;
  const CampaignReport report = RunCampaign(database, id, FakeTrialForTests{}, options);
  EXPECT_EQ(report.status, CampaignReport::Status::kComplete);
  return path;
}

std::string StatisticsText(const std::filesystem::path& path, StatisticsFormat format) {
  TrialDatabase::Options read_only;
  read_only.mode = TrialDatabase::Mode::kReadOnly;
  const TrialDatabase database(path, read_only);
  std::ostringstream out;
  CampaignStatistics statistics = ComputeStatistics(database, *database.LatestCampaign());
  statistics.campaign.created = "(when)";  // the one field that says when, not what
  WriteStatistics(out, {statistics}, format);
  return out.str();
}

std::vector<std::filesystem::path> Shards(const TempDirectory& dir, const CampaignSpec& spec,
                                          int count) {
  std::vector<std::filesystem::path> paths;
  for (int k = 1; k <= count; ++k) {
    paths.push_back(
        RunInto(dir / ("shard" + std::to_string(k) + ".db"), spec, CampaignShard{k, count}));
  }
  return paths;
}

// The message of the merge's refusal; fails the test when it merges.
std::string Refusal(const std::filesystem::path& output,
                    const std::vector<std::filesystem::path>& inputs) {
  try {
    MergeCampaignShards(output, inputs);
  } catch (const CampaignMergeError& error) {
    EXPECT_FALSE(std::filesystem::exists(output)) << "a refused merge left " << output;
    return error.what();
  }
  ADD_FAILURE() << "the merge was not refused";
  return "";
}

TEST(CampaignShards, ParseKOverN) {
  std::string error;
  EXPECT_EQ(ParseCampaignShard("2/5", &error), (CampaignShard{2, 5}));
  EXPECT_EQ(ParseCampaignShard("1/1", &error), (CampaignShard{1, 1}));
  for (const char* bad : {"0/3", "4/3", "3", "a/3", "1/", "/3", "1/3x", "-1/3", "1/0", " 1/3"}) {
    EXPECT_FALSE(ParseCampaignShard(bad, &error)) << bad;
    EXPECT_NE(error.find(std::string("'") + bad + "'"), std::string::npos) << error;
  }
}

TEST(CampaignShards, SlicesCoverEveryTrialOnceAndDifferByAtMostOne) {
  for (int trials : {0, 1, 7, 12, 100, 101}) {
    for (int count : {1, 2, 3, 4, 7, 13}) {
      std::vector<int> seen(static_cast<std::size_t>(trials), 0);
      int smallest = trials, largest = 0;
      for (int k = 1; k <= count; ++k) {
        const TrialRange range = ShardTrials(trials, {k, count});
        smallest = std::min(smallest, range.end - range.first);
        largest = std::max(largest, range.end - range.first);
        for (int i = range.first; i < range.end; ++i) ++seen[static_cast<std::size_t>(i)];
      }
      EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), trials) << trials << " / " << count;
      EXPECT_LE(largest - smallest, 1) << trials << " / " << count;
    }
  }
}

TEST(CampaignShards, AShardRunsOnlyItsSliceAndRecordsIt) {
  TempDirectory dir("shard_slice");
  const auto path = RunInto(dir / "s.db", TestCampaignSpec(10, 40), CampaignShard{2, 3});
  // Slice 2 of 3 of 10 trials: indices 3..5, seeds 43..45.
  EXPECT_EQ(Sql(path, "SELECT trial_index, seed FROM trials ORDER BY trial_index"),
            "3|43\n4|44\n5|45\n");
  EXPECT_EQ(ReadCampaignShard(path, 1), (CampaignShard{2, 3}));
  EXPECT_EQ(Sql(path, "SELECT trial_count, seed_first, seed_last FROM campaigns"), "10|40|49\n");
}

TEST(CampaignMerge, ThreeShardsOfFourEqualTwelveTrialsRunWhole) {
  TempDirectory dir("merge_equal");
  const CampaignSpec spec = TestCampaignSpec(12, 900);
  const auto whole = RunInto(dir / "whole.db", spec);
  const auto shards = Shards(dir, spec, 3);
  // Out of order: the merge does not depend on the order of its inputs.
  const MergeReport report =
      MergeCampaignShards(dir / "merged.db", {shards[1], shards[0], shards[2]});
  EXPECT_EQ(report.trials, 12);
  EXPECT_EQ(report.inputs, 3);
  EXPECT_EQ(DumpDatabase(dir / "merged.db"), DumpDatabase(whole));
  // Issue 16: every trial's tracker usage (schema 3) is carried, so the converged fraction is the
  // whole campaign's.
  const std::string usage =
      "SELECT count(*), sum(mpc_solves), sum(mpc_converged_solves) FROM "
      "tracker_usage";
  EXPECT_EQ(Sql(dir / "merged.db", usage), Sql(whole, usage));
  EXPECT_EQ(Sql(whole, "SELECT count(*) FROM tracker_usage"), "12\n");
  EXPECT_NE(StatisticsText(dir / "merged.db", StatisticsFormat::kTable).find("MPC solves: "),
            std::string::npos);
  for (const StatisticsFormat format :
       {StatisticsFormat::kTable, StatisticsFormat::kJson, StatisticsFormat::kCsv}) {
    EXPECT_EQ(StatisticsText(dir / "merged.db", format), StatisticsText(whole, format));
  }
  // The merged file is a whole campaign: no shard recorded, the same schema as `whole`.
  EXPECT_FALSE(ReadCampaignShard(dir / "merged.db", report.campaign_id));
  EXPECT_EQ(Sql(dir / "merged.db", "SELECT sql FROM sqlite_schema ORDER BY name"),
            Sql(whole, "SELECT sql FROM sqlite_schema ORDER BY name"));
  EXPECT_EQ(Sql(dir / "merged.db", "PRAGMA integrity_check"), "ok\n");
}

TEST(CampaignMerge, RefusesAnExistingOutputAndLeavesItUntouched) {
  TempDirectory dir("merge_existing");
  const auto shards = Shards(dir, TestCampaignSpec(4, 1), 2);
  testing_support::WriteBytes(dir / "out.db", "not mine");
  std::string message;
  try {
    MergeCampaignShards(dir / "out.db", shards);
  } catch (const CampaignMergeError& error) {
    message = error.what();
  }
  EXPECT_NE(message.find("out.db: already exists"), std::string::npos) << message;
  EXPECT_EQ(testing_support::FileBytes(dir / "out.db"), "not mine");
  // An input as output is an existing file too.
  const std::string shard_bytes = testing_support::FileBytes(shards[0]);
  EXPECT_THROW(MergeCampaignShards(shards[0], shards), CampaignMergeError);
  EXPECT_EQ(testing_support::FileBytes(shards[0]), shard_bytes);
  EXPECT_NE(Refusal(dir / "no_such_dir" / "out.db", shards).find("no such directory"),
            std::string::npos);
}

TEST(CampaignMerge, RefusesAMissingShardNamingIt) {
  TempDirectory dir("merge_missing");
  const auto shards = Shards(dir, TestCampaignSpec(12, 1), 3);
  const std::string message = Refusal(dir / "out.db", {shards[0], shards[2]});
  EXPECT_NE(message.find("trials 4..7 (seeds 5..8)"), std::string::npos) << message;
  EXPECT_NE(message.find("shards not given: 2/3"), std::string::npos) << message;
}

TEST(CampaignMerge, RefusesAnUnfinishedShardNamingIt) {
  TempDirectory dir("merge_unfinished");
  const CampaignSpec spec = TestCampaignSpec(12, 1);
  auto shards = Shards(dir, spec, 3);
  Sql(shards[1],
      "DELETE FROM transitions WHERE trial_index = 6; DELETE FROM picks WHERE "
      "trial_index = 6; DELETE FROM tracking WHERE trial_index = 6; DELETE FROM trials "
      "WHERE trial_index = 6");
  const std::string message = Refusal(dir / "out.db", shards);
  EXPECT_NE(message.find("trial 6 (seed 7)"), std::string::npos) << message;
  EXPECT_NE(message.find("unfinished"), std::string::npos) << message;
  EXPECT_NE(message.find("shard2.db (shard 2/3)"), std::string::npos) << message;
}

TEST(CampaignMerge, RefusesDuplicatedSeeds) {
  TempDirectory dir("merge_duplicate");
  const CampaignSpec spec = TestCampaignSpec(6, 1);
  const auto shards = Shards(dir, spec, 2);
  const auto whole = RunInto(dir / "whole.db", spec);
  const std::string message = Refusal(dir / "out.db", {shards[0], shards[1], whole});
  EXPECT_NE(message.find("trial 0 (seed 1) is in both"), std::string::npos) << message;
  EXPECT_NE(Refusal(dir / "out.db", {shards[0], shards[0]}).find("given twice"), std::string::npos);
}

TEST(CampaignMerge, RefusesShardsOfDifferentSplits) {
  TempDirectory dir("merge_splits");
  const CampaignSpec spec = TestCampaignSpec(6, 1);
  const auto half = RunInto(dir / "half.db", spec, CampaignShard{1, 2});
  const auto third = RunInto(dir / "third.db", spec, CampaignShard{3, 3});
  const std::string message = Refusal(dir / "out.db", {half, third});
  EXPECT_NE(message.find("one N"), std::string::npos) << message;
}

// Every content column of the campaign row is compared, whatever it is named.
TEST(CampaignMerge, RefusesShardsOfAnotherCampaignNamingTheColumn) {
  TempDirectory dir("merge_other");
  const CampaignSpec spec = TestCampaignSpec(4, 1);
  const auto first = RunInto(dir / "a.db", spec, CampaignShard{1, 2});
  struct Change {
    const char* column;
    CampaignSpec spec;
  };
  std::vector<Change> changes;
  CampaignSpec other = spec;
  other.mission_text += "# edited\n";
  changes.push_back({"mission_hash", other});
  other = spec;
  other.world = "worlds/cluttered.toml";
  changes.push_back({"world", other});
  other = spec;
  other.fault_scenario_text = "[faults]\ncamera = 1\n";
  changes.push_back({"fault_scenario", other});
  other = spec;
  other.engine = "msm";
  changes.push_back({"engine", other});
  other = spec;
  other.controller = "mpc";
  changes.push_back({"controller", other});
  other = spec;
  other.sortie_version = "0.0.9";
  changes.push_back({"sortie_version", other});
  other = spec;
  other.trial_count = 5;
  changes.push_back({"seed_last", other});  // the first column that differs for 5 trials, not 4
  int n = 0;
  for (const Change& change : changes) {
    const auto second =
        RunInto(dir / ("b" + std::to_string(n++) + ".db"), change.spec, CampaignShard{2, 2});
    const std::string message = Refusal(dir / "out.db", {first, second});
    EXPECT_NE(message.find(std::string("campaigns.") + change.column), std::string::npos)
        << change.column << ": " << message;
  }
  // A column a later schema adds is compared too (issue 21 adds content columns).
  const auto second = RunInto(dir / "added.db", spec, CampaignShard{2, 2});
  for (const auto& path : {first, second}) {
    Sql(path, "ALTER TABLE campaigns ADD COLUMN world_text TEXT NOT NULL DEFAULT ''");
  }
  Sql(second, "UPDATE campaigns SET world_text = 'another world'");
  const std::string message = Refusal(dir / "out.db", {first, second});
  EXPECT_NE(message.find("campaigns.world_text is 'another world', not ''"), std::string::npos)
      << message;
  // And so is a campaign-level table (e.g. the campaign's imported files).
  Sql(second, "UPDATE campaigns SET world_text = ''");
  for (const auto& path : {first, second}) {
    Sql(path, "CREATE TABLE campaign_imports (campaign_id INTEGER, path TEXT, text TEXT)");
  }
  Sql(first, "INSERT INTO campaign_imports VALUES (1, 'uav_basic.mission', 'a')");
  Sql(second, "INSERT INTO campaign_imports VALUES (1, 'uav_basic.mission', 'b')");
  const std::string imports = Refusal(dir / "out.db", {first, second});
  EXPECT_NE(imports.find("the rows of table campaign_imports differ"), std::string::npos)
      << imports;
  Sql(second, "UPDATE campaign_imports SET text = 'a'");
  EXPECT_EQ(MergeCampaignShards(dir / "out.db", {first, second}).trials, 4);
}

// A shard edited or damaged outside sortie: its integer cells used to go through std::stoi/stoll
// unchecked (`sortie: internal error: stoll`, exit 3). Each is refused as the merge's own error,
// naming the file, the table and the row; `sortie merge` exits 2.
TEST(CampaignMerge, RefusesADamagedShardNamingTheFileTableAndRow) {
  TempDirectory dir("merge_damaged");
  const std::vector<std::filesystem::path> shards = Shards(dir, TestCampaignSpec(4, 1), 2);
  const std::string second = shards[1].string();
  ASSERT_EQ(Sql(shards[1], "UPDATE trials SET seed = 'abc' WHERE trial_index = 2"), "");
  std::string message = Refusal(dir / "out.db", shards);
  EXPECT_EQ(message, second +
                         ": trials row (campaign_id 1, trial_index 2): seed is 'abc', not an "
                         "integer; the file is damaged");
  const std::string output = (dir / "out.db").string(), first = shards[0].string();
  const char* argv[] = {"sortie", "merge", output.c_str(), first.c_str(), second.c_str()};
  std::ostringstream out, err;
  EXPECT_EQ(Main(5, argv, out, err), kExitUsage) << err.str();
  EXPECT_NE(err.str().find("sortie merge: " + second + ": trials row"), std::string::npos)
      << err.str();
  EXPECT_FALSE(std::filesystem::exists(dir / "out.db"));

  ASSERT_EQ(Sql(shards[1], "UPDATE trials SET seed = 3 WHERE trial_index = 2"), "");
  ASSERT_EQ(Sql(shards[1], "UPDATE trials SET trial_index = 99999999999 WHERE trial_index = 3"),
            "");
  message = Refusal(dir / "out.db", shards);
  EXPECT_EQ(message, second +
                         ": trials row (campaign_id 1, trial_index 99999999999): trial_index is "
                         "99999999999, not an integer in range; the file is damaged");
  ASSERT_EQ(Sql(shards[1], "UPDATE trials SET trial_index = 3 WHERE trial_index = 99999999999"),
            "");

  ASSERT_EQ(Sql(shards[1], "UPDATE campaign_shards SET shard = 1.5"), "");
  message = Refusal(dir / "out.db", shards);
  EXPECT_EQ(message, second +
                         ": campaign_shards row of campaign 1: shard is 1.5, not an integer; the "
                         "file is damaged");
  ASSERT_EQ(Sql(shards[1], "UPDATE campaign_shards SET shard = 2"), "");
  EXPECT_EQ(MergeCampaignShards(dir / "out.db", shards).trials, 4);  // repaired, it merges
}

TEST(CampaignMerge, RefusesADatabaseWithSeveralCampaigns) {
  TempDirectory dir("merge_several");
  const auto path = RunInto(dir / "two.db", TestCampaignSpec(2, 1));
  RunInto(path, TestCampaignSpec(2, 1));
  const std::string message = Refusal(dir / "out.db", {path});
  EXPECT_NE(message.find("holds 2 campaigns (1, 2)"), std::string::npos) << message;
}

}  // namespace
}  // namespace sortie::app
