#include "app/trials/trial_verdict.h"

namespace sortie::app {

namespace {

std::string CrashDetail(const world::CrashInfo& crash, const std::string& state) {
  return "crash at " + std::to_string(crash.time) + " s: robot body " +
         std::to_string(static_cast<int>(crash.robot_body)) + " hit body kind " +
         std::to_string(static_cast<int>(crash.other)) + " #" + std::to_string(crash.other_index) +
         ", impulse " + std::to_string(crash.impulse) + " N s at " + std::to_string(crash.speed) +
         " m/s, in state " + state;
}

std::string StateName(const dsl::MissionModel& model, int state) {
  return state >= 0 && state < static_cast<int>(model.states.size()) ? model.states[state].name
                                                                     : "?";
}

}  // namespace

bool MissionDeclaresOutcomes(const dsl::MissionModel& model) {
  for (const dsl::State& state : model.states) {
    if (state.outcome.kind != dsl::Outcome::Kind::kNone) return true;
  }
  return false;
}

void MissionVerdict(const dsl::MissionModel& model, const TrialEnding& ending,
                    const ConditionHolds& holds, TrialResult* result) {
  const std::string state = StateName(model, ending.final_state);
  result->outcome = TrialOutcome::kFailure;
  if (ending.end == TrialEnd::kCrash) {
    result->failure_mode = std::string(failure_mode::kCrash);
    result->failure_detail = CrashDetail(ending.crash, state);
    return;
  }
  const dsl::Outcome* outcome =
      ending.end == TrialEnd::kFinal ? &model.states[ending.final_state].outcome : nullptr;
  if (outcome != nullptr && outcome->kind == dsl::Outcome::Kind::kSuccess) {
    for (const dsl::Guard& condition : model.success_conditions) {
      if (!holds(condition)) {
        result->failure_mode = std::string(failure_mode::kSuccessConditionUnmet);
        result->failure_detail =
            "reached " + state + " but `success when " + condition.text + "` does not hold";
        return;
      }
    }
    result->outcome = TrialOutcome::kSuccess;
    result->failure_mode.clear();
    result->failure_detail.clear();
    return;
  }
  if (outcome != nullptr && outcome->kind == dsl::Outcome::Kind::kFailure) {
    result->failure_mode = outcome->failure_mode;
    result->failure_detail =
        outcome->description.empty() ? "reached " + state : outcome->description;
    return;
  }
  result->failure_mode = std::string(failure_mode::kMissionIncomplete);
  result->failure_detail = "ended " + std::string(TrialEndName(ending.end)) + " in state " + state +
                           " without reaching a declared outcome";
}

void LegacyPackageVerdict(const dsl::MissionModel& model, const TrialEnding& ending,
                          const PackageTally& packages, const std::optional<Diagnosis>& diagnosis,
                          TrialResult* result) {
  const std::string state = StateName(model, ending.final_state);
  if (packages.placed == packages.total && ending.end != TrialEnd::kCrash) {
    result->outcome = TrialOutcome::kSuccess;
    result->failure_mode.clear();
    result->failure_detail.clear();
    return;
  }
  result->outcome = TrialOutcome::kFailure;
  // What was observed names the failure (failure_diagnosis.h); else how the trial ended.
  if (diagnosis) {
    result->failure_mode = diagnosis->failure_mode;
    result->failure_detail = diagnosis->evidence;
  }
  if (ending.end == TrialEnd::kCrash) {
    result->failure_mode = std::string(failure_mode::kCrash);
    result->failure_detail = CrashDetail(ending.crash, state);
    return;
  }
  if (!result->failure_mode.empty()) return;
  // Today's wording: a safe-state wait is "manual" in the safety pilot's state, else "hovering".
  const bool manual = ending.end == TrialEnd::kSafeWait && state == "ManualControl";
  const std::string how = ending.end == TrialEnd::kSafeWait ? (manual ? "manual" : "hovering")
                                                            : std::string(TrialEndName(ending.end));
  result->failure_mode = ending.end == TrialEnd::kTimeout ? std::string(failure_mode::kTimeout)
                         : manual                         ? std::string(failure_mode::kManual)
                                  : std::string(failure_mode::kMissionIncomplete);
  result->failure_detail = "ended " + how + " in state " + state + " with " +
                           std::to_string(packages.placed) + "/" + std::to_string(packages.total) +
                           " placed";
}

}  // namespace sortie::app
