// Schema 2 of the trial database (issues 17 and 21): campaigns by content, trial samples, and a
// real version-1 file (made from version 1's own schema text) that still opens and says what it
// lacks, and is migrated in place when opened for writing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "app/trials/source_hash.h"
#include "app/trials/trial_database.h"
#include "app/trials/trial_samples.h"
#include "tests/app/database_test_support.h"

namespace sortie::app {
namespace {

using testing_support::MakeVersion1File;
using testing_support::NewFileSchemaState;
using testing_support::SchemaState;
using testing_support::Sql;
using testing_support::TempDirectory;
using testing_support::TestCampaignSpec;

TrialSamples TwoChannelSamples() {
  SampleChannelBuilder time("time", SampleChannel::Type::kFloat64, {"t:s"});
  SampleChannelBuilder pose("pose", SampleChannel::Type::kFloat32, {"x:m", "yaw:rad"});
  for (int k = 1; k <= 100; ++k) {
    time.Add({0.02 * k});
    pose.Add({std::sin(0.1 * k), k == 50 ? std::numeric_limits<double>::quiet_NaN() : 0.01 * k});
  }
  TrialSamples samples;
  samples.rate_hz = 50.0;
  samples.channels = {time.Build(), pose.Build()};
  return samples;
}

TEST(TrialDatabaseVersion1, OpensReadOnlyAsItIsAndSaysWhatItLacks) {
  TempDirectory dir("v1_read");
  const auto path = dir / "old.db";
  ASSERT_EQ(MakeVersion1File(path, "missions/pick_place.mission"), "");
  const std::string before = testing_support::FileBytes(path);
  {
    TrialDatabase database(path, {.mode = TrialDatabase::Mode::kReadOnly});
    EXPECT_EQ(database.schema_version(), 1);
    const std::vector<std::string> missing = database.MissingFeatures();
    ASSERT_EQ(missing.size(), 6u);
    EXPECT_NE(missing[0].find("campaign inputs by content"), std::string::npos);
    EXPECT_NE(missing[1].find("trial samples"), std::string::npos);
    EXPECT_NE(missing[2].find("hardware trial marks"), std::string::npos);
    EXPECT_FALSE(database.ReadHardwareTrial(1, 0).has_value());
    EXPECT_NE(missing[3].find("mission parameters"), std::string::npos);
    EXPECT_TRUE(database.CampaignParameters(1).empty());
    EXPECT_NE(missing[4].find("injected faults"), std::string::npos);
    EXPECT_NE(missing[5].find("MPC's solve counts"), std::string::npos);
    const CampaignRecord campaign = database.ReadCampaign(1);
    EXPECT_EQ(campaign.mission_name, "pick_place");
    EXPECT_EQ(campaign.seed_first, 7u);
    EXPECT_FALSE(campaign.content_recorded);
    EXPECT_TRUE(database.CampaignFiles(1).empty());
    EXPECT_TRUE(database.ReadSamples(1, 0).empty());
    const auto trial = database.ReadTrial(1, 0);
    ASSERT_TRUE(trial.has_value());
    EXPECT_EQ(trial->result.sim_time, 80.5);
    EXPECT_TRUE(trial->result.samples.empty());
  }
  EXPECT_EQ(testing_support::FileBytes(path), before) << "read-only must not write";
}

TEST(TrialDatabaseVersion1, IsMigratedInPlaceForWritingAndKeepsItsRows) {
  TempDirectory dir("v1_migrate");
  const auto path = dir / "old.db";
  ASSERT_EQ(MakeVersion1File(path, "missions/pick_place.mission"), "");
  {
    TrialDatabase database(path);
    EXPECT_EQ(database.schema_version(), kTrialDatabaseSchemaVersion);
    EXPECT_TRUE(database.MissingFeatures().empty());
    const CampaignRecord old = database.ReadCampaign(1);
    EXPECT_FALSE(old.content_recorded) << "a migrated campaign did not record its inputs";
    EXPECT_EQ(old.trial_count, 2);
    TrialResult result;
    result.outcome = TrialOutcome::kSuccess;
    database.WriteTrial(1, 1, 8, result);  // the old campaign goes on (it records no samples)
    EXPECT_EQ(database.FinishedTrials(1), (std::vector<int>{0, 1}));
    CampaignSpec spec = TestCampaignSpec(1, 0);
    spec.sample_rate = 50.0;
    const std::int64_t id = database.CreateCampaign(spec);
    result.samples = TwoChannelSamples();
    database.WriteTrial(id, 0, 0, result);
    EXPECT_EQ(database.ReadSamples(id, 0), result.samples);
  }
  EXPECT_EQ(Sql(path, "PRAGMA user_version"), "3\n");
  // The migrated file has the version stamps, the integrity and exactly the tables, columns and
  // views of a new one.
  EXPECT_EQ(SchemaState(path), NewFileSchemaState(dir / "new.db"));
}

TEST(TrialDatabaseVersion2, CampaignRecordsItsInputsByContent) {
  TempDirectory dir("v2_content");
  const auto path = dir / "sortie.db";
  CampaignSpec spec = TestCampaignSpec(3, 10);
  spec.files = {
      {"mission", "/m/pick_place.mission", "mission pick_place\nimport \"u.mission\"\n", ""},
      {"import", "/m/u.mission", "states { Landed }\n", ""},
      {"world", "/m/worlds/w.toml", std::string("bytes\0with nul", 14), ""}};
  spec.max_time = 120.0;
  spec.sample_rate = 25.0;
  spec.parameters = "{\"max_time\":120.0}";
  TrialDatabase database(path);
  const std::int64_t id = database.CreateCampaign(spec);
  const CampaignRecord record = database.ReadCampaign(id);
  EXPECT_TRUE(record.content_recorded);
  EXPECT_EQ(record.max_time, 120.0);
  EXPECT_EQ(record.sample_rate, 25.0);
  EXPECT_EQ(record.parameters, spec.parameters);
  EXPECT_EQ(record.sortie_source, SortieSourceHash());
  EXPECT_EQ(record.sortie_source.size(), 64u);
  EXPECT_EQ(record.inputs_hash.size(), 64u);
  const std::vector<CampaignFile> files = database.CampaignFiles(id);
  ASSERT_EQ(files.size(), 3u);
  for (std::size_t i = 0; i < files.size(); ++i) {
    EXPECT_EQ(files[i].role, spec.files[i].role);
    EXPECT_EQ(files[i].path, spec.files[i].path);
    EXPECT_EQ(files[i].content, spec.files[i].content) << "binary content kept byte for byte";
    EXPECT_EQ(files[i].sha256, Sha256Hex(spec.files[i].content));
  }
  // A campaign created without files is not "recorded by content".
  const std::int64_t bare = database.CreateCampaign(TestCampaignSpec(1, 0));
  EXPECT_FALSE(database.ReadCampaign(bare).content_recorded);
  // A different input gives a different inputs_hash (what resume and merge compare).
  spec.files[1].content += "\n";
  EXPECT_NE(database.ReadCampaign(database.CreateCampaign(spec)).inputs_hash, record.inputs_hash);
}

TEST(TrialSamples, RoundTripBitForBitThroughTheDatabaseIncludingNaN) {
  TempDirectory dir("v2_samples");
  TrialDatabase database(dir / "sortie.db");
  CampaignSpec spec = TestCampaignSpec(1, 0);
  spec.sample_rate = 50.0;
  const std::int64_t id = database.CreateCampaign(spec);
  TrialResult result;
  result.samples = TwoChannelSamples();
  database.WriteTrial(id, 0, 0, result);
  const TrialSamples read = database.ReadSamples(id, 0);
  EXPECT_EQ(read, result.samples);
  EXPECT_FALSE(FirstSampleDivergence(result.samples, read).has_value());
  const SampleChannel* pose = read.Find("pose");
  ASSERT_NE(pose, nullptr);
  EXPECT_EQ(pose->count, 100);
  EXPECT_TRUE(std::isnan(pose->At(1, 49)));
  EXPECT_EQ(pose->At(0, 9), static_cast<float>(std::sin(1.0)));
  // The documented row format: fields as "name:unit" text, the count, the encoding.
  EXPECT_EQ(Sql(dir / "sortie.db",
                "SELECT channel, ordinal, encoding, fields, sample_count FROM trial_samples ORDER "
                "BY ordinal"),
            "time|0|zlib-f64-columns|t:s|100\npose|1|zlib-f32-columns|x:m,yaw:rad|100\n");
}

TEST(TrialSamples, FirstDivergenceNamesTimeChannelFieldAndBothValues) {
  const TrialSamples a = TwoChannelSamples();
  TrialSamples b = a;
  SampleChannel& pose = b.channels[1];
  const float changed = 0.25f;
  std::memcpy(pose.data.data() + (1 * 100 + 20) * 4, &changed, 4);  // yaw of sample 20
  const auto divergence = FirstSampleDivergence(a, b);
  ASSERT_TRUE(divergence.has_value());
  EXPECT_EQ(divergence->channel, "pose");
  EXPECT_EQ(divergence->field, "yaw:rad");
  EXPECT_EQ(divergence->sample, 20);
  EXPECT_DOUBLE_EQ(divergence->time, 0.42);
  EXPECT_EQ(divergence->replayed, "0.25");
  EXPECT_EQ(divergence->stored, "0.21");
}

TEST(TrialSamples, DamagedRowIsAnErrorNotACrash) {
  TempDirectory dir("v2_damaged");
  const auto path = dir / "sortie.db";
  TrialDatabase database(path);
  const std::int64_t id = database.CreateCampaign(TestCampaignSpec(1, 0));
  TrialResult result;
  result.samples = TwoChannelSamples();
  database.WriteTrial(id, 0, 0, result);
  Sql(path, "UPDATE trial_samples SET data = x'00010203' WHERE channel = 'pose'");
  EXPECT_THROW(database.ReadSamples(id, 0), TrialDatabaseError);
  Sql(path, "UPDATE trial_samples SET sample_count = 1000000000 WHERE channel = 'time'");
  EXPECT_THROW(database.ReadSamples(id, 0), TrialDatabaseError);
}

}  // namespace
}  // namespace sortie::app
