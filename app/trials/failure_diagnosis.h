// The failure mode of a failed trial, diagnosed from what was observed (issue 16), never from
// what was injected: the monitors that fired in the trace (the behaviours' notes), the drivers'
// health as the robot saw it, and where the packages came to rest in the world. This file and its
// .cc must not include or read the fault injector's record (hw/sim/fault_injector.h); a test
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
//   the plate)                                    → gripper_switch_failed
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
struct HealthObservation {
  std::string driver;      // "camera", "motion_capture"
  double time = 0.0;       // s, mission clock
  bool recovered = false;  // responding again before the trial ended
};

struct DiagnosisInputs {
  const std::vector<dsl::TraceRecord>* trace = nullptr;
  std::vector<PickRecord> picks;
  std::vector<PackageRest> packages;
  std::vector<HealthObservation> health;
};

struct Diagnosis {
  std::string failure_mode;  // failure_mode:: identifier
  std::string evidence;      // what was observed, and when
};

std::optional<Diagnosis> DiagnoseFailure(const DiagnosisInputs& inputs);

}  // namespace sortie::app
