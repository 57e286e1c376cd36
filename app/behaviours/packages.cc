// Package behaviours: which of the world map's packages the camera sees in the pick area, as the
// robot believes (placed packages are no longer candidates).
#include <string>

#include "app/behaviours/behaviour_context.h"
#include "app/behaviours/behaviour_notes.h"
#include "app/behaviours/behaviour_registry.h"

namespace sortie::app {

namespace {

using Raised = std::vector<dsl::Value>;

bool ObjectAvailable(const BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  return c.ClosestVisiblePackage().has_value();
}

// As the robot believes: every package of the world map has been released at its slot. In a
// trial's verdict (`success when all_placed`) the trial's observer answers it from the world
// instead: every package resting in its destination slot (app/trials/trial_verdict.h).
bool AllPlaced(const BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  for (const world::Package& package : c.world().packages) {
    if (c.memory().placed_markers.count(package.marker_id) == 0) return false;
  }
  return true;
}

// As the robot believes: at least one package has been released at its slot. A trial's verdict
// observes the world instead: at least one package resting in its destination slot.
bool SomePlaced(const BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  return !c.memory().placed_markers.empty();
}

bool ObjectDetected(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall& call,
                    double now, Raised& raised) {
  const double seconds = a.Number("for");
  const std::optional<int> closest = c.ClosestVisiblePackage();
  if (!c.HeldFor(call, closest.has_value(), seconds, now)) return false;
  if (c.RaisesArguments(call)) raised.push_back(dsl::Value::Integer(*closest));
  c.Note("object_detected", "package " + std::to_string(*closest));
  return true;
}

bool NoneLeft(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall& call, double now,
              Raised&) {
  const double seconds = a.Number("for");
  // Counted only at rest (the goal reached, or hovering on the autopilot): on the way back from
  // the shelf the table is not in view yet.
  const bool at_rest = c.robot().uav_status() != controllers::ControllerStatus::kActive;
  const bool none =
      c.HeldFor(call, at_rest && !c.ClosestVisiblePackage().has_value(), seconds, now);
  if (none) c.Note("none_left", std::to_string(c.memory().placed_markers.size()) + " placed");
  return none;
}

}  // namespace

void RegisterPackageBehaviours(BehaviourRegistry& r) {
  constexpr auto kArm = Capability::kArm;
  r.Register(Guard("object_available", kArm, "a package marker is visible in the workspace", {},
                   &ObjectAvailable));
  r.Register(Guard(guard::kAllPlaced, kArm,
                   "every package of the world has been placed (a trial's verdict observes the "
                   "world)",
                   {}, &AllPlaced));
  r.Register(Guard(guard::kSomePlaced, kArm,
                   "a package has been placed in its slot (a trial's verdict observes the world)",
                   {}, &SomePlaced));
  r.Register(InternalAction("object_detected", kArm,
                            "a package marker has been visible for a duration (raises with its ID)",
                            {Duration("for", "how long it must stay in view", 0.5)},
                            &ObjectDetected));
  r.Register(InternalAction("none_left", kArm, "no package has been visible for a duration",
                            {Duration("for", "how long no package must be in view", 30.0)},
                            &NoneLeft));
}

}  // namespace sortie::app
