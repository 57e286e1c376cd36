// The verdict of a trial: whether it succeeded and, if not, its failure mode. Two observers,
// chosen by the mission, never by the runner:
//
//   MissionVerdict   the mission declares outcomes (`final state Delivered success`, `success
//                    when ...`): the final state's outcome decides, success conditions must all
//                    hold; a trial that ends without reaching a declared outcome (landed, resting
//                    in a safe state, out of time, a final state without outcome) is incomplete.
//   LegacyPackageVerdict  the mission declares none: today's pick-and-place reading — success iff
//                    every package of the world was placed and nothing crashed, the failure
//                    mode diagnosed from what was observed (failure_diagnosis.h), never from
//                    the injected-fault record.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "app/trials/failure_diagnosis.h"
#include "app/trials/pick_observer.h"
#include "app/trials/trial_result.h"
#include "dsl/mission_model.h"
#include "world/simulation.h"

namespace sortie::app {

// What the runner saw at the end of a trial.
struct TrialEnding {
  TrialEnd end = TrialEnd::kTimeout;
  int final_state = -1;  // the engine's state index
  world::CrashInfo crash;
};

// Whether any final state of the mission declares an outcome (success or failure).
bool MissionDeclaresOutcomes(const dsl::MissionModel& model);

// Evaluates one `success when` condition now (a guard expression over the behaviours).
using ConditionHolds = std::function<bool(const dsl::Guard& condition)>;

// Fills outcome, failure_mode and failure_detail of `result` from the mission's declared outcome.
void MissionVerdict(const dsl::MissionModel& model, const TrialEnding& ending,
                    const ConditionHolds& holds, TrialResult* result);

// --- Legacy observers (no outcome declared) -----------------------------------------------------

// Success iff every package is in its slot and nothing crashed; else a crash, the diagnosis, or
// how the trial ended (timeout, manual, mission_incomplete).
void LegacyPackageVerdict(const dsl::MissionModel& model, const TrialEnding& ending,
                          const PackageTally& packages, const std::optional<Diagnosis>& diagnosis,
                          TrialResult* result);

}  // namespace sortie::app
