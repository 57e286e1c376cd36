// The verdict of a trial: whether it succeeded and, if not, its failure mode — from what the
// mission declares and what the physics did, never from names the runner guesses:
//
//   MissionVerdict   the final state's declared outcome decides (`final state Sorted success`,
//                    `final state Aborted failure operator_abort "..."`); `success when ...`
//                    conditions must all hold, their world-observing guards (ObservedGuard:
//                    `all_placed`) answered from the simulated world, not the robot's belief. A
//                    trial that ends without reaching a declared outcome (landed, resting in a
//                    safe state, out of time, a final state without outcome; any trial of a
//                    mission declaring none) is incomplete; a crash is a crash.
//   AttachDiagnosis  a failure the mission could not name (incomplete, success condition unmet)
//                    takes the diagnosed cause as its mode (DiagnoseFailure, failure_diagnosis.h:
//                    from what was observed, never from the injected-fault record), the
//                    mission's reading kept in the detail. A failure mode the mission declares
//                    is never replaced.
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

// Answers one guard call of a `success when` condition now, with no event arguments.
using CallHolds = std::function<bool(const dsl::BehaviourCall& call)>;

// Fills outcome, failure_mode and failure_detail of `result` from the mission's declared outcome;
// the `success when` conditions are evaluated left to right (not, and, or short-circuit as in the
// engine), each call answered by `call_holds`.
void MissionVerdict(const dsl::MissionModel& model, const TrialEnding& ending,
                    const CallHolds& call_holds, TrialResult* result);

// The guards a trial's verdict answers from the world rather than from the behaviours:
// `all_placed` — every package of the world rests in its destination slot; `some_placed` — at
// least one does (`packages`, from ObservePackages). nullopt for any other guard (the behaviours
// answer it).
std::optional<bool> ObservedGuard(const dsl::BehaviourCall& call, const PackageTally& packages);

// --- Failure diagnosis -----------------------------------------------------------------------

// Replaces a failure mode the mission did not declare (mission_incomplete,
// success_condition_unmet) with the observed `diagnosis`, if any: mode = the diagnosed one,
// detail = its evidence followed by the mission's reading. Success, crashes, timeouts and
// declared failure modes are left as they are.
void AttachDiagnosis(const std::optional<Diagnosis>& diagnosis, TrialResult* result);

}  // namespace sortie::app
