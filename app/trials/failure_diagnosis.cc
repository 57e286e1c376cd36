#include "app/trials/failure_diagnosis.h"

#include <limits>
#include <string>
#include <string_view>

#include "app/behaviours/behaviour_notes.h"
#include "controllers/types.h"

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

// A plate the world keeps against the face this long after the switch reported a drop was not
// dropped, s.
constexpr double kStillHeldAfterDrop = 0.5;

std::string At(double t) { return " at " + std::to_string(t) + " s"; }

std::string Held(bool holding) {
  return holding ? "with a package reported held" : "with no package reported held";
}

// The controller status monitor's reason for a stale pose, as the controller_critical behaviour
// notes it.
std::string_view NoStateEstimate() {
  return controllers::ToString(controllers::CriticalReason::kNoStateEstimate);
}

// The first time the world had a plate against the gripper face within [from, to], if any.
const PlateContact* ContactWithin(const DiagnosisInputs& inputs, double from, double to) {
  for (const PlateContact& contact : inputs.plate_contacts) {
    if (contact.end >= from && contact.start <= to) return &contact;
  }
  return nullptr;
}

// Whether the package a note names ("package 3") rests in its destination slot at the end.
bool RestsInItsSlot(const DiagnosisInputs& inputs, const std::string& detail) {
  constexpr std::string_view kPrefix = note::kPackagePrefix;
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
  // The grasp attempts since the last time the switch reported a plate (or since the last
  // attempts ran out): when the first began, and how many.
  double attempts_since = 0.0;
  int attempts = 0;
  if (inputs.trace != nullptr) {
    for (const dsl::TraceRecord& record : *inputs.trace) {
      if (record.kind == dsl::TraceRecord::Kind::kNote) {
        const std::string& note = record.event;
        if (note == note::kControllerCritical && record.detail == NoStateEstimate()) {
          // The controller lost its pose, and the pose comes from motion capture only.
          first.Offer(record.time, fm::kMotionCaptureLost,
                      note::kControllerCritical + At(record.time) + ": " + record.detail + ", " +
                          Held(holding) + " (the pose comes from motion capture)");
        } else if (note == note::kControllerCritical) {
          first.Offer(record.time, fm::kControllerFailed,
                      note::kControllerCritical + At(record.time) + ": " + record.detail);
        } else if (note == note::kMocapLost) {
          first.Offer(
              record.time, fm::kMotionCaptureLost,
              note::kMocapLost + At(record.time) + ", " + Held(holding) + ": " + record.detail);
        } else if (note == note::kObjectDropped) {
          // The switch stopped reporting a plate that the world kept against the gripper face
          // for another half second or more: the switch failed, the magnet held.
          const PlateContact* still = ContactWithin(inputs, record.time, record.time);
          if (inputs.plate_contacts_observed && still != nullptr &&
              still->end >= record.time + kStillHeldAfterDrop) {
            first.Offer(record.time, fm::kGripperSwitchFailed,
                        note::kObjectDropped + At(record.time) + ": " + record.detail +
                            ", though the plate lay against the gripper face until " +
                            std::to_string(still->end) + " s");
          } else if (!RestsInItsSlot(inputs, record.detail)) {
            // A drop the mission recovered from (the package was picked again and rests in its
            // slot) is not what failed the trial.
            first.Offer(record.time, fm::kGripperFailedToHold,
                        note::kObjectDropped + At(record.time) + ": " + record.detail);
          }
          holding = false;
        } else if (note == note::kGripperEngaged) {
          if (inputs.plate_contacts_observed &&
              ContactWithin(inputs, record.time - kSwitchLag, record.time) == nullptr) {
            first.Offer(record.time, fm::kGripperSwitchFailed,
                        note::kGripperEngaged + At(record.time) + ": " + record.detail +
                            ", though no plate lay against the gripper face then");
          }
          holding = true;
          engaged_in_cycle = true;
          attempts = 0;
        } else if (note == note::kGripperRelease) {
          if (record.detail.rfind(note::kRefused, 0) != 0) holding = false;
        } else if (note == note::kVisualServoPrePick) {
          engaged_in_cycle = false;
          grasping = false;
        } else if (note == note::kPokeGrasp && record.detail.rfind(note::kRefused, 0) != 0) {
          grasping = true;
          if (attempts++ == 0) attempts_since = record.time;
        }
      } else if (record.kind == dsl::TraceRecord::Kind::kRetryExhausted && grasping &&
                 !engaged_in_cycle) {
        // The switch never reported a plate. Whether one touched the face is the world's
        // physics: only then did the switch fail to report it.
        const std::string spent = "grasp retries exhausted" + At(record.time) + " (" +
                                  record.detail + ") without the contact switch reporting the " +
                                  "plate in " + std::to_string(attempts) + " attempt(s) since " +
                                  std::to_string(attempts_since) + " s";
        if (const PlateContact* touched = ContactWithin(inputs, attempts_since, record.time)) {
          first.Offer(record.time, fm::kGripperSwitchFailed,
                      spent + ", though the plate" +
                          (touched->marker >= 0 ? " of package " + std::to_string(touched->marker)
                                                : std::string()) +
                          " lay against the gripper face from " + std::to_string(touched->start) +
                          " s to " + std::to_string(touched->end) + " s");
        } else {
          first.Offer(record.time, fm::kGraspMissed,
                      spent + "; no plate touched the gripper face in them");
        }
        attempts = 0;
      }
    }
  }
  for (const HealthObservation& health : inputs.health) {
    if (health.driver == kCameraDriver && !health.recovered) {
      first.Offer(health.time, fm::kCameraStopped, "camera not responding" + At(health.time));
    }
  }
  // Motion capture unresponsive: the trace tells whether a package was held then.
  for (const HealthObservation& health : inputs.health) {
    if (health.driver != kMotionCaptureDriver || health.recovered || inputs.trace == nullptr) {
      continue;
    }
    bool held = false;
    for (const dsl::TraceRecord& record : *inputs.trace) {
      if (record.time > health.time) break;
      if (record.kind != dsl::TraceRecord::Kind::kNote) continue;
      if (record.event == note::kGripperEngaged) held = true;
      if ((record.event == note::kGripperRelease && record.detail.rfind(note::kRefused, 0) != 0) ||
          record.event == note::kObjectDropped) {
        held = false;
      }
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
