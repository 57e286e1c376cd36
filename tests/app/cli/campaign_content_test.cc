// What a campaign records besides its files (issue 17): the trackers' configuration as one JSON
// object that changes with every tuning value, and the differences `sortie run --resume` names.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "app/cli/campaign_content.h"
#include "app/cli/run_support.h"
#include "app/trials/trial_database.h"

namespace sortie::app {
namespace {

namespace fs = std::filesystem;

TEST(ControllerConfigJson, IsOneObjectThatChangesWithEachTrackerSetting) {
  RobotSystemConfig config;
  const std::string defaults = ControllerConfigJson(config);
  const nlohmann::json json = nlohmann::json::parse(defaults);
  EXPECT_EQ(json.at("tracker"), "acceleration");
  EXPECT_EQ(json.at("acceleration").at("position_gain_xy"), 6.0);
  EXPECT_EQ(json.at("mpc").at("horizon"), 100);
  EXPECT_EQ(json.at("mpc").at("model").at("attitude_stiffness"),
            nlohmann::json({150.0, 150.0, 4.0}));
  EXPECT_EQ(ControllerConfigJson(config), defaults);  // a fixed text for one configuration

  const auto changed = [&](auto edit) {
    RobotSystemConfig other;
    edit(other);
    return ControllerConfigJson(other) != defaults;
  };
  EXPECT_TRUE(
      changed([](RobotSystemConfig& c) { c.tracking_controller = TrackingController::kMpc; }));
  EXPECT_TRUE(changed([](RobotSystemConfig& c) { c.acceleration.velocity_gain_z = 4.5; }));
  EXPECT_TRUE(
      changed([](RobotSystemConfig& c) { c.mpc.stagewise_newton = !c.mpc.stagewise_newton; }));
  EXPECT_TRUE(changed([](RobotSystemConfig& c) { c.mpc.model.thrust_gain = 0.25; }));
  EXPECT_TRUE(changed([](RobotSystemConfig& c) { c.status.max_saturation_time = 1.0; }));
  EXPECT_TRUE(changed([](RobotSystemConfig& c) { c.thrust_gain.command_delay_steps = 2; }));
  EXPECT_TRUE(changed([](RobotSystemConfig& c) { c.euler_bias.max_bias = 0.1; }));
  EXPECT_TRUE(changed([](RobotSystemConfig& c) { c.approach_polynomial.max_speed = 0.2; }));
  EXPECT_TRUE(changed([](RobotSystemConfig& c) { c.integral_gain.z() = 0.0; }));
  EXPECT_TRUE(changed([](RobotSystemConfig& c) { c.marker_timeout = 0.4; }));
}

class ResumeFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sortie_campaign_content_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  CampaignFile Recorded(const std::string& role, const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return {role, path, text, Sha256Hex(text)};
  }
  fs::path dir_;
};

TEST_F(ResumeFilesTest, ChangedAndMissingFilesAreNamedWithBothHashes) {
  const std::vector<CampaignFile> files = {Recorded("mission", "a.mission", "mission a\n"),
                                           Recorded("import", "b.mission", "mission b\n"),
                                           Recorded("world", "w.toml", "[world]\n")};
  EXPECT_TRUE(ChangedCampaignFiles(files).empty());
  std::ofstream(files[1].path, std::ios::app) << "# edited\n";
  fs::remove(files[2].path);
  const std::vector<std::string> changes = ChangedCampaignFiles(files);
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0], "the imported mission file " + files[1].path +
                            " changed since the campaign was created (SHA-256 " +
                            Sha256Hex("mission b\n").substr(0, 12) + "... then, " +
                            Sha256Hex("mission b\n# edited\n").substr(0, 12) + "... now)");
  EXPECT_EQ(changes[1], "the world " + files[2].path + " cannot be read now (SHA-256 " +
                            Sha256Hex("[world]\n").substr(0, 12) +
                            "... when the campaign was created)");
}

TEST_F(ResumeFilesTest, AFileReadNowOrNoLongerIsNamed) {
  const CampaignFile mission = Recorded("mission", "a.mission", "mission a\n");
  const CampaignFile old_import = Recorded("import", "b.mission", "mission b\n");
  const CampaignFile new_import = Recorded("import", "c.mission", "mission c\n");
  EXPECT_TRUE(CampaignFileListDifferences({mission, old_import}, {mission, old_import}).empty());
  const std::vector<std::string> differences =
      CampaignFileListDifferences({mission, old_import}, {mission, new_import});
  ASSERT_EQ(differences.size(), 2u);
  EXPECT_NE(differences[0].find("now also reads the imported mission file " + new_import.path),
            std::string::npos);
  EXPECT_NE(differences[1].find("no longer reads the imported mission file " + old_import.path),
            std::string::npos);
}

TEST(DatabaseErrorText, NamesTheDatabaseOnce) {
  // TrialDatabaseError's messages start with the file; others get it put in front.
  EXPECT_EQ(DatabaseErrorText("x.db", TrialDatabaseError(TrialDatabaseError::Kind::kCannotOpen,
                                                         "x.db: no such trial database")),
            "x.db: no such trial database");
  EXPECT_EQ(DatabaseErrorText("file:x", TrialDatabaseError(TrialDatabaseError::Kind::kCannotOpen,
                                                           "'file:x': not a file path")),
            "'file:x': not a file path");
  EXPECT_EQ(DatabaseErrorText("x.db", std::runtime_error("malformed guard result")),
            "x.db: malformed guard result");
  try {
    TrialDatabase::Options read_only;
    read_only.mode = TrialDatabase::Mode::kReadOnly;
    TrialDatabase("/nonexistent/sortie.db", read_only);
    FAIL() << "opened a missing database";
  } catch (const TrialDatabaseError& error) {
    const std::string text = DatabaseErrorText("/nonexistent/sortie.db", error);
    EXPECT_EQ(text.find("/nonexistent/sortie.db"), 0u) << text;
    EXPECT_EQ(text.find("/nonexistent/sortie.db", 1), std::string::npos) << text;
  }
}

}  // namespace
}  // namespace sortie::app
