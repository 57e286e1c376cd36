#include "app/behaviours/behaviour_context.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "app/behaviours/behaviour_notes.h"

namespace sortie::app {

namespace {

constexpr double kPlaceClearance = 0.06;  // m between the package bottom and the slot surface

}  // namespace

std::string FormatNumber(double value) {
  std::ostringstream out;
  out.precision(4);
  out << value;
  return out.str();
}

std::string FormatVector(const Eigen::Vector3d& v) {
  return "(" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + ")";
}

Eigen::Isometry3d YawPose(const Eigen::Vector3d& position, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = position;
  return pose;
}

BehaviourContext::BehaviourContext(const dsl::MissionModel& model, RobotSystem& robot,
                                   const world::WorldDescription& world,
                                   const world::CollisionWorld* collision,
                                   const dsl::MissionClock& clock, dsl::TraceSink* notes)
    : model_(model),
      robot_(robot),
      world_(world),
      collision_(collision),
      clock_(clock),
      notes_(notes) {
  for (const dsl::State& state : model.states) {
    for (const dsl::InternalAction& internal : state.internal_actions) {
      raises_arguments_[&internal.call] =
          internal.event >= 0 && !model.events[internal.event].parameters.empty();
    }
  }
  memory_.ground_height = robot_.vehicle().position.z();
}

void BehaviourContext::Note(const std::string& what, const std::string& value) const {
  if (notes_ == nullptr) return;
  dsl::TraceRecord record;
  record.kind = dsl::TraceRecord::Kind::kNote;
  record.time = clock_.Now();
  record.event = what;
  record.detail = value;
  notes_->Record(record);
}

void BehaviourContext::ObserveRelease() {
  if (!memory_.released_marker || robot_.gripper().State().contact) return;
  const int marker = *memory_.released_marker;
  if (memory_.released_at_slot) memory_.placed_markers.insert(marker);
  Note(note::kPackageLeft, note::kPackagePrefix + std::to_string(marker) +
                               (memory_.released_at_slot ? " at its slot" : " away from a slot"));
  memory_.released_marker.reset();
  memory_.released_at_slot = false;
}

bool BehaviourContext::HeldFor(const dsl::BehaviourCall& call, bool condition, double seconds,
                               double now) {
  Timer& timer = timers_[&call];
  // A gap of more than two ticks means the state was left in between: start again.
  const double tick = 1.0 / std::max(model_.tick_hz, 1e-3);
  if (!condition || now - timer.last_poll > 2.0 * tick + 1e-9) timer.since = now;
  timer.last_poll = now;
  return condition && now - timer.since >= seconds - 1e-9;
}

bool BehaviourContext::RaisesArguments(const dsl::BehaviourCall& call) const {
  const auto it = raises_arguments_.find(&call);
  return it != raises_arguments_.end() && it->second;
}

double BehaviourContext::Height() const {
  return robot_.vehicle().position.z() - memory_.ground_height;
}

const world::Package* BehaviourContext::PackageByMarker(int marker_id) const {
  for (const world::Package& package : world_.packages) {
    if (package.marker_id == marker_id) return &package;
  }
  return nullptr;
}

const world::Slot* BehaviourContext::SlotById(int slot_id) const {
  for (const world::Slot& slot : world_.slots) {
    if (slot.id == slot_id) return &slot;
  }
  return nullptr;
}

std::optional<int> BehaviourContext::ClosestVisiblePackage() const {
  std::optional<int> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const world::Package& package : world_.packages) {
    if (memory_.placed_markers.count(package.marker_id) > 0) continue;
    if (memory_.held_marker && *memory_.held_marker == package.marker_id) continue;
    if (memory_.released_marker && *memory_.released_marker == package.marker_id) continue;
    const auto pose = robot_.MarkerInWorld(package.marker_id);
    // Out of the pick area is out of the workspace (Table 6.4): not a package to pick.
    if (!pose || !world_.InPickArea(pose->translation())) continue;
    const double distance = (pose->translation() - robot_.vehicle().position).norm();
    if (distance < best_distance) {
      best_distance = distance;
      best = package.marker_id;
    }
  }
  return best;
}

Eigen::Isometry3d BehaviourContext::BodyGoalFacing(const Eigen::Vector3d& effector_target,
                                                   const Eigen::Vector3d& marker_normal,
                                                   double yaw_offset) const {
  // Face the marker: body x along the horizontal inward normal, then turn by the offset.
  const double yaw = std::atan2(-marker_normal.y(), -marker_normal.x()) + yaw_offset;
  const Eigen::Isometry3d yaw_frame = YawPose(Eigen::Vector3d::Zero(), yaw);
  const Eigen::Vector3d body = effector_target - yaw_frame.linear() * robot_.TargetEffectorInBody();
  return YawPose(body, yaw);
}

bool BehaviourContext::ServoEffectorTo(int marker, const Eigen::Isometry3d& marker_pose,
                                       const Eigen::Vector3d& target_in_marker, double yaw_offset,
                                       const char* what, bool slow) {
  const Eigen::Vector3d effector_target = marker_pose * target_in_marker;
  const Eigen::Isometry3d body_goal =
      BodyGoalFacing(effector_target, marker_pose.linear().col(2), yaw_offset);
  const Eigen::Isometry3d goal_in_marker = marker_pose.inverse() * body_goal;
  const bool started =
      robot_.ServoToMarker(marker, goal_in_marker, marker_pose, clock_.Now(), slow);
  memory_.target_acquired = robot_.MarkerInWorld(marker).has_value();
  Note(what, note::kMarkerPrefix + std::to_string(marker) + " effector " +
                 FormatVector(effector_target) + " body " + FormatVector(body_goal.translation()) +
                 (started ? "" : " (refused: no pose estimate or no computer control)"));
  return started;
}

void BehaviourContext::ServoToDestinationSlot(const Eigen::Vector3d& offset, double yaw_offset,
                                              const char* what, bool slow) {
  const world::Package* package =
      memory_.held_marker ? PackageByMarker(*memory_.held_marker) : nullptr;
  const world::Slot* slot = package ? SlotById(package->destination_slot) : nullptr;
  if (slot == nullptr || !slot->marker) {
    Note(what, "refused: no held package or its slot has no marker");
    robot_.AbortUav();
    return;
  }
  memory_.target_kind = ServoTarget::kSlot;
  memory_.target_marker = slot->marker->id;
  // The shelf is mapped: servo from the map's marker pose, then on live sightings.
  const Eigen::Isometry3d marker_pose =
      robot_.MarkerInWorld(memory_.target_marker).value_or(slot->marker->pose);
  // Facing the marker, turned by the offset: the held package turns with the body.
  const double yaw =
      std::atan2(-marker_pose.linear()(1, 2), -marker_pose.linear()(0, 2)) + yaw_offset;
  const Eigen::Vector3d release_world =
      slot->pose.translation() +
      Eigen::Vector3d(0, 0, package->HalfExtents().z() + kPlaceClearance) +
      YawPose(Eigen::Vector3d::Zero(), yaw).linear() * memory_.held_plate_offset;
  const Eigen::Vector3d release_in_marker = slot->marker->pose.inverse() * release_world;
  ServoEffectorTo(memory_.target_marker, marker_pose, release_in_marker + offset, yaw_offset, what,
                  slow);
}

bool BehaviourContext::GoalInsideRoom(const Eigen::Vector3d& goal) const {
  const double margin = 0.4;  // the body's half size plus a little
  for (int axis = 0; axis < 3; ++axis) {
    const double low = world_.room.min[axis] + (axis == 2 ? 0.3 : margin);
    const double high = world_.room.max[axis] - margin;
    if (!(goal[axis] >= low && goal[axis] <= high)) return false;
  }
  return true;
}

bool BehaviourContext::PathClear(const Eigen::Vector3d& goal) const {
  if (collision_ == nullptr) return true;
  constexpr int kSamples = 40;
  std::vector<world::RobotConfiguration> samples;
  samples.reserve(kSamples + 1);
  const Eigen::Vector3d start = robot_.vehicle().position;
  const double yaw = robot_.vehicle().yaw();
  const hw::JointVector joints = robot_.arm().State().angles;
  for (int i = 0; i <= kSamples; ++i) {
    world::RobotConfiguration config;
    config.body_pose = YawPose(start + (goal - start) * (static_cast<double>(i) / kSamples), yaw);
    config.shoulder = joints.x();
    config.elbow = joints.y();
    samples.push_back(config);
  }
  return collision_->Clearance(samples, 0.05).clear;
}

}  // namespace sortie::app
