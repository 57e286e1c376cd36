// The verdict's observers (issue 15): the guards a verdict answers from the world, and a
// diagnosed cause attached only to failures the mission could not name.
#include "app/trials/trial_verdict.h"

#include <gtest/gtest.h>

namespace sortie::app {
namespace {

dsl::BehaviourCall Call(const std::string& name) {
  dsl::BehaviourCall call;
  call.name = name;
  return call;
}

TEST(TrialVerdict, AllPlacedIsAnsweredFromTheWorldsTally) {
  PackageTally tally;
  tally.total = 4;
  tally.placed = 3;
  EXPECT_EQ(ObservedGuard(Call("all_placed"), tally), false);
  EXPECT_EQ(ObservedGuard(Call("some_placed"), tally), true);
  tally.placed = 4;
  EXPECT_EQ(ObservedGuard(Call("all_placed"), tally), true);
  tally.placed = 0;
  EXPECT_EQ(ObservedGuard(Call("some_placed"), tally), false);
  // Guards the world does not observe are the behaviours' to answer.
  EXPECT_EQ(ObservedGuard(Call("holding_object"), tally), std::nullopt);
}

TrialResult Failed(std::string_view mode, const std::string& detail) {
  TrialResult result;
  result.outcome = TrialOutcome::kFailure;
  result.failure_mode = std::string(mode);
  result.failure_detail = detail;
  return result;
}

const Diagnosis kDiagnosis{"gripper_failed_to_hold", "the package fell at 12 s while held"};

TEST(TrialVerdict, ADiagnosisNamesAFailureTheMissionCouldNotName) {
  TrialResult incomplete = Failed(failure_mode::kMissionIncomplete, "ended safe_wait in Hovering");
  AttachDiagnosis(kDiagnosis, &incomplete);
  EXPECT_EQ(incomplete.failure_mode, "gripper_failed_to_hold");
  EXPECT_EQ(incomplete.failure_detail,
            "the package fell at 12 s while held (the mission: ended safe_wait in Hovering)");
  TrialResult unmet = Failed(failure_mode::kSuccessConditionUnmet, "reached Sorted but ...");
  AttachDiagnosis(kDiagnosis, &unmet);
  EXPECT_EQ(unmet.failure_mode, "gripper_failed_to_hold");
}

TEST(TrialVerdict, ADeclaredFailureModeACrashOrASuccessIsNeverRelabelled) {
  TrialResult declared = Failed("operator_abort", "Operator aborted");
  AttachDiagnosis(kDiagnosis, &declared);
  EXPECT_EQ(declared.failure_mode, "operator_abort");
  EXPECT_EQ(declared.failure_detail, "Operator aborted");
  TrialResult crash = Failed(failure_mode::kCrash, "crash at 3 s");
  AttachDiagnosis(kDiagnosis, &crash);
  EXPECT_EQ(crash.failure_mode, failure_mode::kCrash);
  TrialResult success;
  success.outcome = TrialOutcome::kSuccess;
  AttachDiagnosis(kDiagnosis, &success);
  EXPECT_TRUE(success.failure_mode.empty());
  TrialResult undiagnosed = Failed(failure_mode::kMissionIncomplete, "ended timeout");
  AttachDiagnosis(std::nullopt, &undiagnosed);
  EXPECT_EQ(undiagnosed.failure_mode, failure_mode::kMissionIncomplete);
}

// The hardware trial's two own modes used to be bare literals with no description ("" in `sortie
// stats`' failure-mode table). Every mode sortie writes is a failure_mode:: constant with one.
TEST(FailureModes, TheHardwareModesAreConstantsWithDescriptions) {
  EXPECT_EQ(failure_mode::kInterrupted, "interrupted");
  EXPECT_EQ(failure_mode::kLinkLost, "link_lost");
  for (const char* mode : {"interrupted", "link_lost", "manual", "crash", "mission_incomplete",
                           "success_condition_unmet", "timeout"}) {
    EXPECT_FALSE(FailureModeDescription(mode).empty()) << mode;
  }
  EXPECT_TRUE(FailureModeDescription("a_missions_own_mode").empty());
}

}  // namespace
}  // namespace sortie::app
