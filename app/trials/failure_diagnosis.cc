#include "app/trials/failure_diagnosis.h"

#include <limits>
#include <string>
#include <string_view>

namespace sortie::app {

namespace {

struct Evidence {
  double time = std::numeric_limits<double>::infinity();
  std::string mode;
  std::string what;
  void Offer(double t, std::string_view m, std::string w) {
    if (t < time) {
      time = t;
      mode = std::string(m);
      what = std::move(w);
    }
  }
};

std::string At(double t) { return " at " + std::to_string(t) + " s"; }

std::string Held(bool holding) {
  return holding ? "with a package reported held" : "with no package reported held";
}

// The controller status monitor's reason for a stale pose (controllers::ToString of
// CriticalReason::kNoStateEstimate, as the controller_critical behaviour notes it).
constexpr std::string_view kNoStateEstimate = "no state estimate";

// Whether the package a note names ("package 3") rests in its destination slot at the end.
bool RestsInItsSlot(const DiagnosisInputs& inputs, const std::string& detail) {
  constexpr std::string_view kPrefix = "package ";
  if (detail.rfind(kPrefix, 0) != 0 || detail.size() == kPrefix.size()) return false;
  int marker = 0;
  for (std::size_t i = kPrefix.size(); i < detail.size(); ++i) {
    if (detail[i] < '0' || detail[i] > '9') return false;
    marker = marker * 10 + (detail[i] - '0');
  }
  for (const PackageRest& rest : inputs.packages) {
    if (rest.marker == marker) return rest.in_destination;
  }
  return false;
}

}  // namespace

std::optional<Diagnosis> DiagnoseFailure(const DiagnosisInputs& inputs) {
  namespace fm = failure_mode;
  Evidence first;
  bool holding = false;
  bool engaged_in_cycle = false;
  bool grasping = false;
  if (inputs.trace != nullptr) {
    for (const dsl::TraceRecord& record : *inputs.trace) {
      if (record.kind == dsl::TraceRecord::Kind::kNote) {
        const std::string& note = record.event;
        if (note == "controller_critical" && record.detail == kNoStateEstimate) {
          // The controller lost its pose, and the pose comes from motion capture only.
          first.Offer(record.time, fm::kMotionCaptureLost,
                      "controller_critical" + At(record.time) + ": " + record.detail + ", " +
                          Held(holding) + " (the pose comes from motion capture)");
        } else if (note == "controller_critical") {
          first.Offer(record.time, fm::kControllerFailed,
                      "controller_critical" + At(record.time) + ": " + record.detail);
        } else if (note == "mocap_lost") {
          first.Offer(record.time, fm::kMotionCaptureLost,
                      "mocap_lost" + At(record.time) + ", " + Held(holding) + ": " + record.detail);
        } else if (note == "object_dropped") {
          // A drop the mission recovered from (the package was picked again and rests in its
          // slot) is not what failed the trial.
          if (!RestsInItsSlot(inputs, record.detail)) {
            first.Offer(record.time, fm::kGripperFailedToHold,
                        "object_dropped" + At(record.time) + ": " + record.detail);
          }
          holding = false;
        } else if (note == "gripper_engaged") {
          holding = true;
          engaged_in_cycle = true;
        } else if (note == "gripper_release") {
          holding = false;
        } else if (note == "visual_servo_pre_pick") {
          engaged_in_cycle = false;
          grasping = false;
        } else if (note == "poke_grasp" && record.detail.rfind("refused", 0) != 0) {
          grasping = true;
        }
      } else if (record.kind == dsl::TraceRecord::Kind::kRetryExhausted && grasping &&
                 !engaged_in_cycle) {
        first.Offer(record.time, fm::kGripperSwitchFailed,
                    "grasp retries exhausted" + At(record.time) +
                        " without the contact switch reporting the plate (" + record.detail + ")");
      }
    }
  }
  for (const HealthObservation& health : inputs.health) {
    if (health.driver == "camera" && !health.recovered) {
      first.Offer(health.time, fm::kCameraStopped, "camera not responding" + At(health.time));
    }
  }
  // Motion capture unresponsive: the trace tells whether a package was held then.
  for (const HealthObservation& health : inputs.health) {
    if (health.driver != "motion_capture" || health.recovered || inputs.trace == nullptr) {
      continue;
    }
    bool held = false;
    for (const dsl::TraceRecord& record : *inputs.trace) {
      if (record.time > health.time) break;
      if (record.kind != dsl::TraceRecord::Kind::kNote) continue;
      if (record.event == "gripper_engaged") held = true;
      if (record.event == "gripper_release" || record.event == "object_dropped") held = false;
    }
    first.Offer(health.time, fm::kMotionCaptureLost,
                "motion capture not responding" + At(health.time) + ", " + Held(held));
  }
  if (!first.mode.empty()) return Diagnosis{first.mode, first.what};

  for (const PackageRest& rest : inputs.packages) {
    if (rest.in_destination) continue;
    for (const PickRecord& pick : inputs.picks) {
      if (pick.object_marker == rest.marker && pick.place_time) {
        return Diagnosis{std::string(fm::kObjectMisplaced),
                         "package " + std::to_string(rest.marker) +
                             " was released but rests outside its slot " + pick.destination_slot +
                             (rest.where.empty() ? "" : ", " + rest.where)};
      }
    }
  }
  for (const PackageRest& rest : inputs.packages) {
    if (rest.in_destination || rest.in_pick_area) continue;
    bool picked = false;
    for (const PickRecord& pick : inputs.picks) {
      picked = picked || (pick.object_marker == rest.marker && pick.pick_time);
    }
    if (!picked) {
      return Diagnosis{std::string(fm::kObjectOutOfWorkspace),
                       "package " + std::to_string(rest.marker) +
                           " was never picked and rests outside the pick area" +
                           (rest.where.empty() ? "" : ", " + rest.where)};
    }
  }
  return std::nullopt;
}

}  // namespace sortie::app
