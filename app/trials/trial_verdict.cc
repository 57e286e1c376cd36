#include "app/trials/trial_verdict.h"

#include "app/behaviours/behaviour_notes.h"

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

// The guard expression's node `node`, each call answered by `call_holds`.
bool Holds(const dsl::Guard& guard, const CallHolds& call_holds, int node) {
  const dsl::GuardNode& n = guard.nodes[node];
  switch (n.kind) {
    case dsl::GuardNode::Kind::kCall:
      return call_holds(guard.calls[n.call]);
    case dsl::GuardNode::Kind::kNot:
      return !Holds(guard, call_holds, n.left);
    case dsl::GuardNode::Kind::kAnd:
      return Holds(guard, call_holds, n.left) && Holds(guard, call_holds, n.right);
    case dsl::GuardNode::Kind::kOr:
      return Holds(guard, call_holds, n.left) || Holds(guard, call_holds, n.right);
  }
  return false;
}

// A `success when` condition: the root is the last node; an empty one holds.
bool ConditionHolds(const dsl::Guard& condition, const CallHolds& call_holds) {
  return condition.nodes.empty() ||
         Holds(condition, call_holds, static_cast<int>(condition.nodes.size()) - 1);
}

}  // namespace

bool MissionDeclaresOutcomes(const dsl::MissionModel& model) {
  for (const dsl::State& state : model.states) {
    if (state.outcome.kind != dsl::Outcome::Kind::kNone) return true;
  }
  return false;
}

void MissionVerdict(const dsl::MissionModel& model, const TrialEnding& ending,
                    const CallHolds& call_holds, TrialResult* result) {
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
      if (!ConditionHolds(condition, call_holds)) {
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

std::optional<bool> ObservedGuard(const dsl::BehaviourCall& call, const PackageTally& packages) {
  if (call.name == guard::kAllPlaced) return packages.placed == packages.total;
  if (call.name == guard::kSomePlaced) return packages.placed > 0;
  return std::nullopt;
}

void AttachDiagnosis(const std::optional<Diagnosis>& diagnosis, TrialResult* result) {
  if (!diagnosis || result->outcome == TrialOutcome::kSuccess) return;
  if (result->failure_mode != failure_mode::kMissionIncomplete &&
      result->failure_mode != failure_mode::kSuccessConditionUnmet) {
    return;
  }
  result->failure_detail = diagnosis->evidence + " (the mission: " + result->failure_detail + ")";
  result->failure_mode = diagnosis->failure_mode;
}

}  // namespace sortie::app
