// Gripper behaviours: the magnet wheel of the chapter-6 gripper (grip, release) and its
// proximity switch (holding, engaged, dropped).
#include <string>

#include "app/behaviours/behaviour_context.h"
#include "app/behaviours/behaviour_notes.h"
#include "app/behaviours/behaviour_registry.h"

namespace sortie::app {

namespace {

using Raised = std::vector<dsl::Value>;

void GripperGrip(BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  const hw::CommandResult result = c.robot().gripper().Grip();
  MissionMemory& memory = c.memory();
  // A package released whose plate the switch still reports (the magnet did not let go) is
  // held again by a grip: the robot still carries it.
  if (result == hw::CommandResult::kAccepted && memory.released_marker &&
      c.robot().gripper().State().contact) {
    memory.held_marker = memory.released_marker;
    memory.carrying = true;
    memory.released_marker.reset();
    memory.released_at_slot = false;
    c.robot().SignalPayloadChange();
    c.Note("gripper_grip",
           note::kPackagePrefix + std::to_string(*memory.held_marker) +
               " still on the gripper, held again: " + std::string(hw::ToString(result)));
    return;
  }
  c.Note("gripper_grip", std::string(hw::ToString(result)));
}

// The release is the robot's belief of a placement only once the switch clears
// (BehaviourContext::ObserveRelease); a release the gripper refused leaves the package held.
void GripperRelease(BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  const hw::CommandResult result = c.robot().gripper().Release();
  MissionMemory& memory = c.memory();
  const std::string outcome(hw::ToString(result));
  if (memory.held_marker && result != hw::CommandResult::kAccepted) {
    c.Note(note::kGripperRelease, std::string(note::kRefused) + ": package " +
                                      std::to_string(*memory.held_marker) +
                                      " still held: " + outcome);
    return;
  }
  if (memory.held_marker) {
    memory.released_marker = memory.held_marker;
    memory.released_at_slot = memory.target_kind == ServoTarget::kSlot;
    c.Note(note::kGripperRelease,
           note::kPackagePrefix + std::to_string(*memory.held_marker) + " released: " + outcome);
  } else {
    c.Note(note::kGripperRelease, outcome);
  }
  memory.held_marker.reset();
  memory.carrying = false;
  c.robot().SignalPayloadChange();
}

bool HoldingObject(const BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  return c.robot().gripper().State().contact;
}

bool GripperEngaged(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall& call,
                    double now, Raised& raised) {
  const double seconds = a.Number("for");
  const bool contact = c.robot().gripper().State().contact;
  if (!c.HeldFor(call, contact, seconds, now)) return false;
  MissionMemory& memory = c.memory();
  if (!memory.held_marker && memory.target_kind == ServoTarget::kPackage) {
    memory.held_marker = memory.target_marker;
    memory.carrying = true;
    c.robot().SignalPayloadChange();
    // Where the plate sits relative to the package centre, in the robot's yaw frame, for placing.
    if (const world::Package* package = c.PackageByMarker(memory.target_marker)) {
      const Eigen::Matrix3d to_yaw_frame =
          Eigen::AngleAxisd(-c.robot().vehicle().yaw(), Eigen::Vector3d::UnitZ())
              .toRotationMatrix();
      memory.held_plate_offset =
          to_yaw_frame * package->pose.linear() * package->plate_in_package.translation();
    }
  }
  if (c.RaisesArguments(call) && memory.held_marker) {
    raised.push_back(dsl::Value::Integer(*memory.held_marker));
  }
  c.Note(note::kGripperEngaged, memory.held_marker
                                    ? note::kPackagePrefix + std::to_string(*memory.held_marker)
                                    : "contact");
  return true;
}

bool ObjectDropped(BehaviourContext& c, const Arguments&, const dsl::BehaviourCall&, double,
                   Raised&) {
  const bool contact = c.robot().gripper().State().contact;
  MissionMemory& memory = c.memory();
  if (memory.carrying && !contact) {
    c.Note(note::kObjectDropped, memory.held_marker
                                     ? note::kPackagePrefix + std::to_string(*memory.held_marker)
                                     : "package");
    memory.carrying = false;
    memory.held_marker.reset();
    c.robot().SignalPayloadChange();
    return true;
  }
  return false;
}

}  // namespace

void RegisterGripperBehaviours(BehaviourRegistry& r) {
  constexpr auto kArm = Capability::kArm;
  r.Register(Action("gripper_grip", kArm, "turn the magnet wheel to the attracting position", {},
                    &GripperGrip));
  r.Register(Action(note::kGripperRelease, kArm,
                    "turn the magnet wheel by 90 deg to repel the held package", {},
                    &GripperRelease));
  r.Register(Guard("holding_object", kArm, "the gripper switch reports an attached package", {},
                   &HoldingObject));
  r.Register(InternalAction(note::kGripperEngaged, kArm,
                            "the gripper switch has reported contact for a duration; the raised "
                            "event carries the package's marker ID",
                            {Duration("for", "how long the contact must last", 1.0)},
                            &GripperEngaged));
  r.Register(InternalAction(note::kObjectDropped, kArm,
                            "the gripper switch lost contact while carrying", {}, &ObjectDropped));
}

}  // namespace sortie::app
