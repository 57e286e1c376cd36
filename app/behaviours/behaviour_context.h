// What behaviours work on: the robot system, the world's map (packages, slots, shelf markers),
// the mission clock and trace, and the little the behaviours remember between calls (the home
// pose, the package or marker being servoed on, the package held). One per trial.
//
// Guards receive it as const: the const accessors give them the robot's state but no command,
// and no way to change what the behaviours remember. Notes (TraceRecord::kNote) may be written
// from const code: they record, they do not decide.
//
// Visual-servoing goals are expressed in the frame of the marker they servo on (z out of the
// marker's face, towards the robot), as offsets (dx, dy, dz) from a natural target point: the
// package's mating plate for picks, and for places the release point of the held package over
// its destination slot (its bottom 6 cm above the slot surface, centred on the slot). Goals are
// for the end effector; the body pose follows from the arm's commanded pose, facing the marker
// (plus the call's `yaw` offset).
//
// "for:" durations count consecutive polls on the mission clock for which the condition held; a
// state that is left and re-entered starts them again.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "app/robot/robot_system.h"
#include "dsl/behaviour_host.h"
#include "dsl/clock.h"
#include "dsl/mission_model.h"
#include "dsl/trace.h"
#include "world/collision_world.h"
#include "world/world_file.h"

namespace sortie::app {

// What the behaviours are working on.
enum class ServoTarget { kNone, kPackage, kSlot, kMarker };

// What the behaviours remember between calls.
struct MissionMemory {
  std::optional<Eigen::Vector4d> home;  // x, y, z, yaw
  bool airborne_commanded = false;
  double ground_height = 0.0;  // body height when landed at the start
  ServoTarget target_kind = ServoTarget::kNone;
  int target_marker = -1;              // marker being servoed on / picked
  bool target_acquired = false;        // its marker has been seen since the servo started
  std::optional<int> held_marker;      // package marker held since the grip engaged
  bool carrying = false;               // the switch has reported the package held
  std::set<int> placed_markers;        // packages released at their slot and seen to leave the
                                       // gripper (the robot's belief, not the world's)
  std::optional<int> released_marker;  // released, the switch not yet clear of its plate
  bool released_at_slot = false;       // that release was at a slot (target_kind kSlot)
  std::vector<Eigen::Vector4d> route;  // follow_route: waypoints x, y, z, yaw (issue 15)
  int route_index = -1;                // the waypoint flown to last (-1: no route)
  Eigen::Vector3d held_plate_offset = Eigen::Vector3d::Zero();  // package centre -> plate, yaw
};

class BehaviourContext {
 public:
  // `collision` may be null (goal_valid then checks the room bounds only); `notes` receives the
  // behaviours' kNote records (may be null). The ground height is the robot's height now.
  BehaviourContext(const dsl::MissionModel& model, RobotSystem& robot,
                   const world::WorldDescription& world, const world::CollisionWorld* collision,
                   const dsl::MissionClock& clock, dsl::TraceSink* notes);

  RobotSystem& robot() { return robot_; }
  const RobotSystem& robot() const { return robot_; }
  MissionMemory& memory() { return memory_; }
  const MissionMemory& memory() const { return memory_; }
  const world::WorldDescription& world() const { return world_; }
  const dsl::MissionModel& model() const { return model_; }
  double Now() const { return clock_.Now(); }

  // A kNote trace record "what: value" at the mission clock's time.
  void Note(const std::string& what, const std::string& value) const;

  // A released package counts placed (at a slot) only once the contact switch no longer reports
  // its plate: called before every behaviour runs, so the robot's belief follows the switch, not
  // the release command (a magnet that did not let go keeps the package held).
  void ObserveRelease();

  // Whether `condition` has held for `seconds` on consecutive polls of this call (a gap of more
  // than two ticks means the state was left in between: the count starts again).
  bool HeldFor(const dsl::BehaviourCall& call, bool condition, double seconds, double now);
  // Whether the event this internal action raises carries arguments (an id for Picked(id: int)).
  bool RaisesArguments(const dsl::BehaviourCall& call) const;

  double Height() const;  // m above the take-off ground
  // The unplaced, unheld package marker in the pick area closest to the vehicle, if seen.
  std::optional<int> ClosestVisiblePackage() const;
  const world::Package* PackageByMarker(int marker_id) const;
  const world::Slot* SlotById(int slot_id) const;
  bool GoalInsideRoom(const Eigen::Vector3d& goal) const;
  bool PathClear(const Eigen::Vector3d& goal) const;

  // The body pose that puts the end effector on `effector_target` facing along -marker_normal,
  // turned by `yaw_offset` (rad) about the effector target's vertical.
  Eigen::Isometry3d BodyGoalFacing(const Eigen::Vector3d& effector_target,
                                   const Eigen::Vector3d& marker_normal,
                                   double yaw_offset = 0.0) const;
  // Starts visual servoing of the end effector to `target_in_marker` on `marker`; notes it.
  bool ServoEffectorTo(int marker, const Eigen::Isometry3d& marker_pose,
                       const Eigen::Vector3d& target_in_marker, double yaw_offset, const char* what,
                       bool slow = false);
  // Servo the held package to its destination slot's release point, offset by (dx, dy, dz) in
  // the slot marker's frame.
  void ServoToDestinationSlot(const Eigen::Vector3d& offset, double yaw_offset, const char* what,
                              bool slow);

 private:
  struct Timer {
    double since = 0.0;
    double last_poll = -1e300;
  };

  const dsl::MissionModel& model_;
  RobotSystem& robot_;
  const world::WorldDescription& world_;
  const world::CollisionWorld* collision_;
  const dsl::MissionClock& clock_;
  dsl::TraceSink* notes_;
  MissionMemory memory_;
  std::unordered_map<const dsl::BehaviourCall*, Timer> timers_;
  std::unordered_map<const dsl::BehaviourCall*, bool> raises_arguments_;
};

// Text for notes: 4 significant digits, vectors as "(x, y, z)".
std::string FormatNumber(double value);
std::string FormatVector(const Eigen::Vector3d& v);
Eigen::Isometry3d YawPose(const Eigen::Vector3d& position, double yaw);

}  // namespace sortie::app
