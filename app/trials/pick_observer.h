// Package bookkeeping of a trial, built in one place from what was observed: the pick cycles
// from the behaviours' trace notes, and where each package came to rest from the simulation.
// Nothing here decides how the mission goes; the behaviours never write these records.
#pragma once

#include <functional>
#include <vector>

#include "app/trials/failure_diagnosis.h"
#include "app/trials/trial_result.h"
#include "dsl/trace.h"
#include "world/simulation.h"
#include "world/world_file.h"

namespace sortie::app {

// The pick cycles of a trace, read from the behaviours' notes (app/behaviours/*.cc):
//   visual_servo_pre_pick "marker M ..."   a cycle for package M starts (or a dropped package's
//                                           record is picked up again); its time is t0
//   poke_grasp (not "refused: ...")        an attempt of the open cycle
//   gripper_engaged "package M"             first time while nothing is held, if
//                                           `held_physically(t, M)`: held, pick time
//   gripper_release (not "refused: ...")    with a package held: placed, place time; cycle ends
//   object_dropped                          the held package is lost; cycle ends
// success stays false: only the world knows where a package came to rest (ObservePackages).
// `held_physically` is where the switch's word is checked against what else was observed (the
// simulation's plate contacts); on hardware the switch is all there is.
std::vector<PickRecord> PicksFromTrace(
    const std::vector<dsl::TraceRecord>& trace, const world::WorldDescription& world,
    const std::function<bool(double, int)>& held_physically = [](double, int) { return true; });

// The picking phase of a trace, over which Table 6.3 reports its tracking errors ("error in
// quadrotor position and yaw for picking an object"): each pick attempt, from its servo to the
// package (an accepted visual_servo_pre_pick note) until the first of gripper_engaged (held),
// abort_controllers (the attempt given up), object_dropped, gripper_release or another
// visual_servo_pre_pick; an attempt still open at the end of the trace ends at its last record.
// The retreat after a failed attempt and the carrying and placing are not picking.
std::vector<TimeInterval> PickingIntervals(const std::vector<dsl::TraceRecord>& trace);

struct PackageTally {
  std::vector<PickRecord> picks;  // success: released in its destination slot, per the world
  int placed = 0;                 // packages resting in their destination slot at the end
  int total = 0;                  // packages of the world
};

// `contacts`: the world's plate contacts over the trial (PlateContactObserver); a
// gripper_engaged note with no contact within kSwitchLag of it is not a pick.
PackageTally ObservePackages(const std::vector<dsl::TraceRecord>& trace,
                             const world::WorldDescription& world,
                             const world::Simulation& simulation,
                             const std::vector<PlateContact>& contacts);

// Copies the tally into the result's package columns (picks, placed, total).
void RecordPackages(const PackageTally& packages, TrialResult* result);

}  // namespace sortie::app
