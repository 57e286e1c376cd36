// The failure mode of a failed trial, diagnosed from what was observed (issue 16), never from
// what was injected: the monitors that fired in the trace (the behaviours' notes), the drivers'
// health as the robot saw it, whether the world's physics ever put a package's plate against the
// gripper face, and where the packages came to rest in the world. The inputs are gathered by
// app/trials/diagnosis_observer.h and app/trials/pick_observer.h. None of these files, nor the
// verdict, may include or read the fault injector's record (hw/sim/fault_injector.h); a test
// (tests/app/trials/failure_diagnosis_test.cc) fails if they do.
//
// Rules, earliest observed evidence first (times on the mission clock):
//   controller_critical note "no state estimate" (the pose, which only motion capture gives,
//   went stale), mocap_lost note, or motion capture not responding for good
//                                                 → motion_capture_lost (the evidence says
//                                                   whether a package was held then)
//   any other controller_critical note            → controller_failed
//   camera driver not responding for good          → camera_stopped
//   object_dropped note, unless that package rests in its slot at the end (re-picked and placed)
//                                                 → gripper_failed_to_hold
//   a grasp whose attempts ran out with no gripper_engaged note (the switch never reported
//   the plate), and the world had a plate against the gripper face during one of those
//   attempts (it touched; the switch did not say so)  → gripper_switch_failed
//   the same, but no plate ever touched the face in those attempts (the poke missed the plate:
//   nothing says the switch failed)              → grasp_missed
// and, with no such event, from where the packages rest at the end:
//   a package released but not in its destination slot → object_misplaced
//   a package never picked, resting outside the pick area → object_out_of_workspace
// Otherwise: nullopt (the caller falls back to how the trial ended).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/trials/trial_result.h"
#include "dsl/trace.h"

namespace sortie::app {

// Where one package came to rest, from the world at the end of the trial.
struct PackageRest {
  int marker = -1;
  bool in_destination = false;  // resting in its destination slot
  bool in_pick_area = false;    // still where packages are picked from
  std::string where;            // for the evidence: "in slot high_left", "at (x, y, z) m"
};

// A driver the robot saw stop responding (its DriverStatus): when, and whether it responded
// again later. Only a driver that stopped for good is evidence; a dropout it came back from is
// evidence only through what the mission saw of it (a mocap_lost note, a stale pose).
inline constexpr char kCameraDriver[] = "camera";
inline constexpr char kMotionCaptureDriver[] = "motion_capture";
struct HealthObservation {
  std::string driver;      // kCameraDriver, kMotionCaptureDriver
  double time = 0.0;       // s, mission clock
  bool recovered = false;  // responding again before the trial ended
};

// A time a package's plate lay against the gripper face, from the world's physics (the
// simulation's own contact test: with the plant's magnet a plate flush against the face, attached
// or not; with the ideal latch, a plate attached), whatever the gripper's switch driver reported.
struct PlateContact {
  double start = 0.0;  // s, mission clock: the first physics step in contact
  double end = 0.0;    // s: the last step in contact (the trial's end if still in contact)
  int marker = -1;     // the package's marker when the world names it, else -1
};

// How long after the world's plate contact ended a gripper_engaged note may still be its report
// (the note is written on the tick after the switch's last sample), s.
inline constexpr double kSwitchLag = 0.1;

struct DiagnosisInputs {
  const std::vector<dsl::TraceRecord>* trace = nullptr;
  std::vector<PickRecord> picks;
  std::vector<PackageRest> packages;
  std::vector<HealthObservation> health;
  std::vector<PlateContact> plate_contacts;  // in time order, not overlapping
  // Whether plate_contacts were observed (a simulated trial): then the switch's reports are
  // checked against them.
  bool plate_contacts_observed = false;
};

struct Diagnosis {
  std::string failure_mode;  // failure_mode:: identifier
  std::string evidence;      // what was observed, and when
};

std::optional<Diagnosis> DiagnoseFailure(const DiagnosisInputs& inputs);

}  // namespace sortie::app
