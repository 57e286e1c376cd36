// Injected vs diagnosed (issue 16): the injected faults reach the trial database beside the
// diagnosis, and the confusion matrix counts each fault that took effect against what the trial
// was diagnosed with.
#include "app/stats/confusion_matrix.h"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "app/stats/statistics.h"
#include "hw/sim/fault_scenario.h"
#include "tests/app/database_test_support.h"

namespace sortie::app {
namespace {

using testing_support::TempDirectory;
using testing_support::TestCampaignSpec;

TrialResult Failed(std::string mode, std::vector<InjectedFault> faults) {
  TrialResult result;
  result.outcome = TrialOutcome::kFailure;
  result.failure_mode = std::move(mode);
  result.failure_detail = "observed";
  result.packages_total = 4;
  result.sim_time = 60.0;
  result.faults_injected = std::move(faults);
  return result;
}

InjectedFault Effective(std::string fault) {
  return {std::move(fault), 5.0, "what the injector did", true, 5.5, "what changed"};
}

InjectedFault WithoutEffect(std::string fault) {
  return {std::move(fault), 7.0, "armed, nothing to act on", false, 0.0, ""};
}

TEST(InjectedFaults, RoundTripThroughTheTrialDatabase) {
  TempDirectory dir("injected");
  TrialDatabase database(dir / "sortie.db");
  const std::int64_t id = database.CreateCampaign(TestCampaignSpec(2, 1));
  const TrialResult written = Failed(
      "camera_stopped", {Effective("camera_stops"), WithoutEffect("object_misplaced_on_shelf")});
  database.WriteTrial(id, 0, 1, written);
  TrialResult success;
  success.outcome = TrialOutcome::kSuccess;
  database.WriteTrial(id, 1, 2, success);

  const auto stored = database.ReadTrial(id, 0);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->result.faults_injected, written.faults_injected);
  EXPECT_EQ(
      database.InjectedVsDiagnosedFaults(id),
      (std::vector<InjectedVsDiagnosed>{{0, "camera_stopped", "camera_stops", true},
                                        {0, "camera_stopped", "object_misplaced_on_shelf", false},
                                        {1, "", "", false}}));
}

// The confusion matrix names the faults as the fault scenario parser does (app/stats cannot
// include hw/sim, so this test ties the two): each Table 6.4 kind maps to its own described
// failure mode, every other kind to none.
TEST(ConfusionMatrix, EveryTable64FaultKindMapsToADescribedMode) {
  constexpr int kTable64Kinds = 7;  // hw/sim/fault_scenario.h: "The first seven are ... Table 6.4"
  const auto kinds = hw::sim::AllFaultKinds();
  ASSERT_EQ(static_cast<int>(kinds.size()), hw::sim::kFaultKindCount);
  std::set<std::string_view> modes;
  for (int i = 0; i < hw::sim::kFaultKindCount; ++i) {
    const std::string_view fault = hw::sim::FaultName(kinds[i]);
    const std::string_view mode = Table64ModeOfFault(fault);
    if (i < kTable64Kinds) {
      EXPECT_FALSE(mode.empty()) << fault;
      EXPECT_FALSE(FailureModeDescription(mode).empty()) << fault << " -> " << mode;
      EXPECT_TRUE(modes.insert(mode).second) << fault << " shares " << mode;
    } else {
      EXPECT_TRUE(mode.empty()) << fault << " is outside Table 6.4";
    }
  }
  // A missed grasp is diagnosed from the physics; no fault stands for it.
  EXPECT_FALSE(modes.contains(failure_mode::kGraspMissed));
}

TEST(ConfusionMatrix, CountsEachEffectiveFaultAgainstTheDiagnosis) {
  const std::vector<InjectedVsDiagnosed> trials = {
      {0, "camera_stopped", "camera_stops", true},      // detected as itself
      {1, "mission_incomplete", "camera_stops", true},  // as something else
      {2, "", "controller_failure", true},              // not detected: the trial succeeded
      {3, "", "camera_stops", false},                   // injected, no effect: not blamed
      {4, "controller_failed", "", false},              // a failure with no fault
      {5, "", "", false},                               // a clean success
      {6, "object_misplaced", "wind_gusts", true},      // outside Table 6.4
      {6, "object_misplaced", "object_misplaced_on_shelf", true},  // two effective faults
  };
  const ConfusionMatrix matrix = BuildConfusionMatrix(trials);
  ASSERT_EQ(matrix.rows.size(), 5u);
  // Table 6.4's order: misplaced, ..., controller failure, ..., camera; then others; then none.
  EXPECT_EQ(matrix.rows[0].fault, "object_misplaced_on_shelf");
  EXPECT_EQ(matrix.rows[0].AsItself(), 1);
  EXPECT_EQ(matrix.rows[1].fault, "controller_failure");
  EXPECT_EQ(matrix.rows[1].trials, 1);
  EXPECT_EQ(matrix.rows[1].AsItself(), 0);
  EXPECT_EQ(matrix.rows[1].diagnosed.at("success"), 1);
  const ConfusionRow& camera = matrix.rows[2];
  EXPECT_EQ(camera.fault, "camera_stops");
  EXPECT_EQ(camera.expected_mode, "camera_stopped");
  EXPECT_EQ(camera.trials, 2);
  EXPECT_EQ(camera.AsItself(), 1);
  EXPECT_EQ(camera.diagnosed.at("mission_incomplete"), 1);
  EXPECT_EQ(matrix.rows[3].fault, "wind_gusts");
  EXPECT_EQ(matrix.rows[3].expected_mode, "");
  const ConfusionRow& none = matrix.rows[4];
  EXPECT_EQ(none.fault, "");
  EXPECT_EQ(none.trials, 3);  // trials 3, 4 and 5
  EXPECT_EQ(none.diagnosed.at("success"), 2);
  EXPECT_EQ(none.diagnosed.at("controller_failed"), 1);
  EXPECT_EQ(matrix.no_effect, (std::map<std::string, int>{{"camera_stops", 1}}));
}

TEST(ConfusionMatrix, SortieStatsPrintsItFromTheDatabase) {
  TempDirectory dir("stats");
  TrialDatabase database(dir / "sortie.db");
  const std::int64_t id = database.CreateCampaign(TestCampaignSpec(2, 1));
  database.WriteTrial(
      id, 0, 1, Failed("gripper_switch_failed", {Effective("gripper_switch_fails_to_detect")}));
  database.WriteTrial(id, 1, 2, Failed("controller_failed", {}));
  const CampaignStatistics statistics = ComputeStatistics(database, id);
  ASSERT_EQ(statistics.injected_vs_diagnosed.rows.size(), 2u);
  EXPECT_EQ(statistics.injected_vs_diagnosed.rows[0].AsItself(), 1);
  std::ostringstream table, json;
  WriteStatistics(table, {statistics}, StatisticsFormat::kTable);
  EXPECT_NE(table.str().find("Injected vs diagnosed"), std::string::npos) << table.str();
  EXPECT_NE(table.str().find("gripper_switch_fails_to_detect"), std::string::npos);
  EXPECT_NE(table.str().find("(no fault took effect)"), std::string::npos);
  WriteStatistics(json, {statistics}, StatisticsFormat::kJson);
  EXPECT_NE(json.str().find("\"injected_vs_diagnosed\": {\"rows\": [{\"fault\": "
                            "\"gripper_switch_fails_to_detect\", \"expected_mode\": "
                            "\"gripper_switch_failed\", \"trials\": 1, \"as_itself\": 1"),
            std::string::npos)
      << json.str();
}

}  // namespace
}  // namespace sortie::app
