// Visual-servoing behaviours (§6.3.3, §6.3.4): servo the end effector to poses relative to AR
// markers seen by the on-board camera — a package's plate before picking, the destination
// slot's release point before and while placing, any given marker — and the poke grasp.
// Offsets (dx, dy, dz) are in the marker's frame (BehaviourContext); `yaw` turns the body from
// facing the marker.
#include <cmath>
#include <string>

#include "app/behaviours/behaviour_context.h"
#include "app/behaviours/behaviour_notes.h"
#include "app/behaviours/behaviour_registry.h"
#include "controllers/poke_reference.h"
#include "controllers/polynomial_reference.h"

namespace sortie::app {

namespace {

constexpr double kPokeOvershoot = 0.03;  // m the poke's deepest point lies beyond the plate

// A polynomial approach to the poke's standoff, then the poke itself (§6.3.3 then §6.3.4).
class ApproachThenPoke final : public controllers::ReferenceTrajectory {
 public:
  ApproachThenPoke(controllers::PolynomialReference approach, controllers::PokeReference poke)
      : approach_(std::move(approach)), poke_(std::move(poke)) {}
  controllers::ReferencePoint Evaluate(double t) const override {
    return t < approach_.Duration() ? approach_.Evaluate(t)
                                    : poke_.Evaluate(t - approach_.Duration());
  }
  double Duration() const override { return approach_.Duration() + poke_.Duration(); }

 private:
  controllers::PolynomialReference approach_;
  controllers::PokeReference poke_;
};

Eigen::Vector3d Offset(const Arguments& a) {
  return Eigen::Vector3d(a.Number("dx"), a.Number("dy"), a.Number("dz"));
}

void VisualServoPrePick(BehaviourContext& c, const Arguments& a, dsl::EventArguments event) {
  const Eigen::Vector3d offset = Offset(a);
  const double yaw_offset = a.Number("yaw");
  // The package the triggering event names (PackageFound(id)), else the closest one in view.
  std::optional<int> marker;
  if (!event.empty() && event[0].type == dsl::ValueType::kInteger) {
    marker = static_cast<int>(event[0].integer);
  } else {
    marker = c.ClosestVisiblePackage();
  }
  const world::Package* package = marker ? c.PackageByMarker(*marker) : nullptr;
  const auto marker_pose = marker ? c.robot().MarkerInWorld(*marker) : std::nullopt;
  if (package == nullptr || !marker_pose) {
    c.Note(note::kVisualServoPrePick, "refused: no package marker in view");
    c.robot().AbortUav();
    return;
  }
  c.memory().target_kind = ServoTarget::kPackage;
  c.memory().target_marker = *marker;
  const Eigen::Vector3d plate_in_marker =
      (package->marker_in_package.inverse() * package->plate_in_package).translation();
  c.ServoEffectorTo(*marker, *marker_pose, plate_in_marker + offset, yaw_offset,
                    note::kVisualServoPrePick);
}

void PokeGrasp(BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  const double amplitude = a.Number("amplitude");
  const double period = a.Number("period");
  const MissionMemory& memory = c.memory();
  const world::Package* package = memory.target_kind == ServoTarget::kPackage
                                      ? c.PackageByMarker(memory.target_marker)
                                      : nullptr;
  if (package == nullptr) {
    c.Note(note::kPokeGrasp, note::kNoPackageSelected);
    return;
  }
  // The plate from the servo's filtered marker estimate (the arm may hide the marker now).
  const auto live = c.robot().MarkerInWorld(memory.target_marker);
  if (!live) {
    c.Note(note::kPokeGrasp,
           "refused: marker " + std::to_string(memory.target_marker) + " not in view");
    return;
  }
  const Eigen::Isometry3d marker_pose = *live;
  const Eigen::Isometry3d plate =
      marker_pose * package->marker_in_package.inverse() * package->plate_in_package;
  const Eigen::Vector3d normal_out = marker_pose.linear().col(2);  // towards the robot
  // Deepest point of the poke kPokeOvershoot beyond the plate: p_0 + 2 A n (§6.3.4).
  const Eigen::Vector3d standoff_effector =
      plate.translation() + normal_out * (2.0 * amplitude - kPokeOvershoot);
  const Eigen::Isometry3d body = c.BodyGoalFacing(standoff_effector, normal_out);
  const double yaw = std::atan2(body.linear()(1, 0), body.linear()(0, 0));
  controllers::PolynomialReferenceConfig approach_config;
  approach_config.max_speed = 0.2;
  approach_config.min_duration = 2.0;
  auto approach = controllers::PolynomialReference::RestToRest(
      c.robot().vehicle().position, c.robot().vehicle().yaw(), body.translation(), yaw,
      approach_config);
  controllers::PokeReferenceConfig poke_config;
  poke_config.amplitude = amplitude;
  poke_config.period = period;
  controllers::PokeReference poke(body.translation(), -normal_out, yaw, poke_config);
  const bool started = c.robot().Track(
      std::make_unique<ApproachThenPoke>(std::move(approach), std::move(poke)), c.Now());
  c.Note(note::kPokeGrasp, "plate " + FormatVector(plate.translation()) + " standoff " +
                               FormatVector(body.translation()) + (started ? "" : " (refused)"));
}

void VisualServoPrePlace(BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  c.ServoToDestinationSlot(Offset(a), a.Number("yaw"), "visual_servo_pre_place", /*slow=*/false);
}

void VisualServoPlace(BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  // The release point itself, approached gently (the extended arm dips as the vehicle tilts).
  c.ServoToDestinationSlot(Offset(a), 0.0, "visual_servo_place", /*slow=*/true);
}

void VisualServoToMarker(BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  const int marker = static_cast<int>(a.Integer("marker"));
  const Eigen::Vector3d offset = Offset(a);
  const double yaw_offset = a.Number("yaw");
  const auto marker_pose = c.robot().MarkerInWorld(marker);
  if (!marker_pose) {
    c.Note("visual_servo_to_marker", "refused: marker " + std::to_string(marker) + " not in view");
    c.robot().AbortUav();
    return;
  }
  c.memory().target_kind = ServoTarget::kMarker;
  c.memory().target_marker = marker;
  c.ServoEffectorTo(marker, *marker_pose, offset, yaw_offset, "visual_servo_to_marker");
}

bool TrackingValid(const BehaviourContext& c, const Arguments&, dsl::EventArguments event) {
  const RobotSystem& robot = c.robot();
  const MissionMemory& memory = c.memory();
  if (!robot.tracker_output().healthy) return false;
  if (!event.empty() && event[0].type == dsl::ValueType::kInteger) {
    return robot.MarkerInWorld(static_cast<int>(event[0].integer)).has_value();
  }
  if (memory.target_kind == ServoTarget::kSlot || memory.target_kind == ServoTarget::kMarker) {
    return robot.MarkerInWorld(memory.target_marker).has_value();
  }
  return c.ClosestVisiblePackage().has_value() ||
         (memory.target_marker >= 0 && robot.MarkerInWorld(memory.target_marker).has_value());
}

bool MarkerVisible(const BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  return c.robot().MarkerInWorld(static_cast<int>(a.Integer("marker"))).has_value();
}

const char* const kYawOffset =
    "heading offset from facing the marker (positive: counter-clockwise)";

}  // namespace

void RegisterServoingBehaviours(BehaviourRegistry& r) {
  constexpr auto kArm = Capability::kArm;
  r.Register(Action(note::kVisualServoPrePick, kArm,
                    "servo to a pose relative to the closest package's marker, before picking",
                    {Length("dx", "effector offset from the plate along the marker's x", 0.0),
                     Length("dy", "effector offset from the plate along the marker's y", 0.0),
                     Length("dz", "effector offset out of the marker's face", 0.5),
                     Angle("yaw", kYawOffset, 0.0)},
                    &VisualServoPrePick, /*waits_for_outcome=*/true));
  r.Register(Action(note::kPokeGrasp, kArm,
                    "pick: move the end effector onto the package plate and oscillate until it "
                    "engages",
                    {Length("amplitude", "the poke's amplitude A (§6.3.4)", 0.05),
                     Duration("period", "the poke's period", 2.0)},
                    &PokeGrasp, true));
  r.Register(
      Action("visual_servo_pre_place", kArm,
             "servo to a pose relative to the destination marker chosen from the picked "
             "package's ID",
             {Length("dx", "offset from the release point along the marker's x", 0.0),
              Length("dy", "offset from the release point along the marker's y", 0.0),
              Length("dz", "offset out of the marker's face", 0.3), Angle("yaw", kYawOffset, 0.0)},
             &VisualServoPrePlace, true));
  r.Register(Action("visual_servo_place", kArm,
                    "servo the package onto its destination slot (destination marker from its ID)",
                    {Length("dx", "offset from the release point along the marker's x", 0.0),
                     Length("dy", "offset from the release point along the marker's y", 0.0),
                     Length("dz", "offset out of the marker's face", 0.05)},
                    &VisualServoPlace, true));
  r.Register(Action("visual_servo_to_marker", kArm, "servo to a pose relative to a given marker",
                    {Integer("marker", "the AR marker's ID"),
                     Length("dx", "effector offset along the marker's x", 0.0),
                     Length("dy", "effector offset along the marker's y", 0.0),
                     Length("dz", "effector offset out of the marker's face", 0.5),
                     Angle("yaw", kYawOffset, 0.0)},
                    &VisualServoToMarker, true));
  r.Register(Guard("tracking_valid", kArm, "the marker tracker is healthy and sees a target", {},
                   &TrackingValid));
  r.Register(Guard("marker_visible", kArm, "a given marker is tracked",
                   {Integer("marker", "the AR marker's ID")}, &MarkerVisible));
}

}  // namespace sortie::app
