// TrialResult: the value one simulated (or flown) trial produces, and the only thing the campaign
// machinery and the trial database know about a trial. The trial runner fills it; Campaign writes
// it to the TrialDatabase in one transaction; `sortie stats` reads it back as Tables 6.3 / 6.4.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "app/robot/robot_metrics.h"
#include "app/trials/trial_samples.h"
#include "dsl/trace.h"

namespace sortie::app {

enum class TrialOutcome {
  kSuccess,  // the mission's declared success outcome was reached and its conditions held
             // (a mission declaring none never succeeds: app/trials/trial_verdict.h)
  kFailure,  // anything else; TrialResult::failure_mode says which
};

// Failure-mode identifiers stored in trials.failure_mode. The first seven are the rows of the
// thesis's Table 6.4; the rest are outcomes a simulation adds. Any other non-empty string is
// accepted (a new fault type need not touch this file); FailureModeDescription then returns "".
namespace failure_mode {
inline constexpr std::string_view kObjectMisplaced = "object_misplaced";
inline constexpr std::string_view kGripperFailedToHold = "gripper_failed_to_hold";
inline constexpr std::string_view kMotionCaptureLost = "motion_capture_lost";
inline constexpr std::string_view kControllerFailed = "controller_failed";
inline constexpr std::string_view kGripperSwitchFailed = "gripper_switch_failed";
inline constexpr std::string_view kObjectOutOfWorkspace = "object_out_of_workspace";
inline constexpr std::string_view kCameraStopped = "camera_stopped";
inline constexpr std::string_view kCrash = "crash";  // collision or fall detected by the world
// A trial out of time was recorded so by sortie 0.1.0 until the mission's own outcome decided
// trials (bff6e3b); it is kMissionIncomplete now. Nothing produces it any more: it stays so that
// `sortie stats` still describes the trials of databases written before.
inline constexpr std::string_view kTimeout = "timeout";
inline constexpr std::string_view kManual = "manual";  // a (simulated) safety pilot took over
// Hardware trials (app/hardware/hardware_trial.h): stopped by Ctrl-C or SIGTERM before the mission
// reached a final state; the vehicle's heartbeat was lost in flight.
inline constexpr std::string_view kInterrupted = "interrupted";
inline constexpr std::string_view kLinkLost = "link_lost";
// The trial ended without reaching an outcome the mission declares: landed, rested in a safe
// state, out of time, or a final state without an outcome.
inline constexpr std::string_view kMissionIncomplete = "mission_incomplete";
// A grasp's attempts ran out with no plate ever touching the gripper face (the world's physics):
// the poke missed the plate (a servo to a wrong marker pose, a plate knocked away), which no row
// of Table 6.4 names. A switch that did not report a plate that touched is gripper_switch_failed.
inline constexpr std::string_view kGraspMissed = "grasp_missed";
// The mission reached a final state declared `success` but a `success when` condition failed.
inline constexpr std::string_view kSuccessConditionUnmet = "success_condition_unmet";
}  // namespace failure_mode

// The wording of Table 6.4 for the known modes ("Gripper failed to hold onto object"), a short
// sentence for the simulation-only ones, "" for an unknown identifier.
inline std::string_view FailureModeDescription(std::string_view mode) {
  namespace fm = failure_mode;
  if (mode == fm::kObjectMisplaced) return "Object misplaced in shelf while placing";
  if (mode == fm::kGripperFailedToHold) return "Gripper failed to hold onto object";
  if (mode == fm::kMotionCaptureLost) return "Lost motion capture while gripping";
  if (mode == fm::kControllerFailed) return "Controller failed after multiple retries";
  if (mode == fm::kGripperSwitchFailed) return "Proximity sensor failed to detect object";
  if (mode == fm::kObjectOutOfWorkspace) return "Object went out of workspace";
  if (mode == fm::kCameraStopped) return "Camera stops responding due to driver errors";
  if (mode == fm::kCrash) return "Vehicle crashed (collision or fall)";
  if (mode == fm::kTimeout) return "Trial ran out of time";
  if (mode == fm::kManual) return "Safety pilot took manual control";
  if (mode == fm::kInterrupted) return "Stopped by the operator (Ctrl-C) before the mission ended";
  if (mode == fm::kLinkLost) return "Lost the vehicle's link (heartbeat) in flight";
  if (mode == fm::kGraspMissed) return "Grasp attempts ran out without touching the plate";
  if (mode == fm::kMissionIncomplete) return "Mission ended without reaching its outcome";
  if (mode == fm::kSuccessConditionUnmet) return "A success condition did not hold at the end";
  return "";
}

// One package the trial tried to move, as the pick observer read it from the trace and the world
// (app/trials/pick_observer.h). A package picked, dropped and picked again is one record with
// attempts == 2.
struct PickRecord {
  int object_marker = -1;            // the package's AR marker id
  std::string destination_slot;      // the shelf slot it was meant for (world file name)
  int attempts = 0;                  // pick attempts, including the successful one
  std::optional<double> pick_time;   // s from the start of the pick cycle until the package was
                                     // held ("pickup time", Figure 6.11); empty: never held
  std::optional<double> place_time;  // s from the start of the pick cycle until it was released
                                     // in a slot ("total time", Figure 6.11); empty: never placed
  bool success = false;              // placed in destination_slot

  friend bool operator==(const PickRecord&, const PickRecord&) = default;
};

// Why the runner stopped a trial (app/trials/trial_runner.h).
enum class TrialEnd {
  kFinal,     // the mission entered a final state
  kCrash,     // the world detected a collision or a fall
  kLanded,    // back on the ground in the initial state after flying
  kSafeWait,  // rested in a `safe state` with no operator event left to come
  kTimeout,   // the sim-time budget ran out
};

inline std::string_view TrialEndName(TrialEnd end) {
  switch (end) {
    case TrialEnd::kFinal:
      return "final";
    case TrialEnd::kCrash:
      return "crash";
    case TrialEnd::kLanded:
      return "landed";
    case TrialEnd::kSafeWait:
      return "safe_wait";
    case TrialEnd::kTimeout:
      return "timeout";
  }
  return "";
}

// A fault the simulator injected into a trial (issue 16), kept beside the diagnosis so that
// statistics can set one against the other; the diagnosis never reads it
// (app/trials/failure_diagnosis.h). Stored in the trial database's injected_faults table.
struct InjectedFault {
  std::string fault;         // hw/sim fault name, e.g. "camera_stops"
  double start_time = 0.0;   // s, mission clock
  std::string detail;        // what the injector did
  bool took_effect = false;  // the plant or a sensor behaved differently because of it
  double effect_time = 0.0;  // s, when it first did (took_effect only)
  std::string effect;        // how (took_effect only)
  friend bool operator==(const InjectedFault&, const InjectedFault&) = default;
};

struct TrialResult {
  TrialOutcome outcome = TrialOutcome::kFailure;
  std::string failure_mode;    // "" iff outcome == kSuccess; else a failure_mode:: id (or other)
  std::string failure_detail;  // free text for a human: which fault, which state, ...
  int packages_placed = 0;
  int packages_total = 0;  // packages the trial was given (the pick-success denominator)
  std::vector<PickRecord> picks;
  std::optional<TrackingMetrics> tracking;  // empty if the vehicle never flew
  // The same while picking (Table 6.3; PickingIntervals in pick_observer.h); empty if it never
  // picked.
  std::optional<TrackingMetrics> picking_tracking;
  double sim_time = 0.0;                // s of simulated (mission-clock) time
  double wall_time = 0.0;               // s of wall time; Campaign measures and sets it
  std::vector<dsl::TraceRecord> trace;  // every engine record, in sequence order
  TrialSamples samples;                 // time series (`--samples`); empty when off
  // Not stored in the trial database (trace and picks say the same to a reader):
  std::string final_state;            // the engine's state when the trial ended
  TrialEnd end = TrialEnd::kTimeout;  // why the runner stopped it
  TrackerUsage trackers;              // which trajectory trackers flew, how often
  // Stored (injected_faults table): each fault that started, in the order it did.
  std::vector<InjectedFault> faults_injected;

  friend bool operator==(const TrialResult&, const TrialResult&) = default;
};

// A TraceSink that keeps a trial's records in memory so that they reach the database in the
// trial's single transaction. Give it to the engine; at the end move Take() into
// TrialResult::trace. One per trial (one thread), not shared.
class TrialTraceBuffer final : public dsl::TraceSink {
 public:
  void Record(const dsl::TraceRecord& record) override { records_.push_back(record); }
  const std::vector<dsl::TraceRecord>& records() const { return records_; }
  std::vector<dsl::TraceRecord> Take() { return std::move(records_); }

 private:
  std::vector<dsl::TraceRecord> records_;
};

}  // namespace sortie::app
