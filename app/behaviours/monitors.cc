// Monitor behaviours: internal actions that watch the controllers (status of §6.2.2, the MPC's
// solves), the motion-capture stream, the marker tracker and the ground contact, and fire the
// events a mission recovers on.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "app/behaviours/behaviour_context.h"
#include "app/behaviours/behaviour_notes.h"
#include "app/behaviours/behaviour_registry.h"

namespace sortie::app {

namespace {

using Raised = std::vector<dsl::Value>;

bool ControllerConverged(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall&, double,
                         Raised&) {
  const double position_tolerance = a.Number("position_tolerance");
  const double yaw_tolerance = a.Number("yaw_tolerance");
  const RobotSystem& robot = c.robot();
  const bool converged = robot.uav_status() == controllers::ControllerStatus::kConverged &&
                         robot.position_error() <= position_tolerance &&
                         robot.yaw_error() <= yaw_tolerance;
  if (converged) {
    c.Note("controller_converged", "position error " + FormatNumber(robot.position_error()) +
                                       " m, yaw error " + FormatNumber(robot.yaw_error()) + " rad");
  }
  return converged;
}

bool ControllerCritical(BehaviourContext& c, const Arguments&, const dsl::BehaviourCall&, double,
                        Raised&) {
  const bool critical = c.robot().uav_status() == controllers::ControllerStatus::kCritical;
  if (critical) {
    c.Note(note::kControllerCritical,
           std::string(controllers::ToString(c.robot().uav_critical_reason())));
  }
  return critical;
}

bool MpcSolver(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall& call, double now,
               Raised&) {
  const std::string& wanted = a.Text("status");
  const double seconds = a.Number("for");
  const auto status = c.robot().mpc_solver_status();
  std::string name = status ? std::string(controllers::ToString(*status)) : "";
  std::replace(name.begin(), name.end(), ' ', '_');  // "budget spent" -> "budget_spent"
  const bool held = c.HeldFor(call, status && name == wanted, seconds, now);
  if (held) c.Note("mpc_solver", name);
  return held;
}

bool MocapLost(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall&, double now,
               Raised&) {
  const bool lost = c.robot().MotionCaptureAge(now) > a.Number("for");
  if (lost) {
    c.Note(note::kMocapLost, "no pose for " + FormatNumber(c.robot().MotionCaptureAge(now)) + " s");
  }
  return lost;
}

bool Landed(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall&, double, Raised&) {
  const double height = a.Number("height");
  const RobotSystem& robot = c.robot();
  // Only fresh data puts the vehicle on the ground (issue 18): not the last landed state of an
  // autopilot that stopped answering (a lost link), nor a pose dead-reckoned across a dropout.
  if (robot.autopilot().Status().health == hw::DriverHealth::kNotResponding) return false;
  const hw::AutopilotState state = robot.autopilot().State();
  return state.mode == hw::FlightMode::kLanded || (robot.vehicle_valid() && c.Height() < height &&
                                                   std::abs(robot.vehicle().velocity.z()) < 0.05);
}

bool TrackingLost(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall& call,
                  double now, Raised&) {
  const double seconds = a.Number("for");
  MissionMemory& memory = c.memory();
  const bool seen =
      memory.target_marker >= 0 && c.robot().MarkerInWorld(memory.target_marker).has_value();
  memory.target_acquired = memory.target_acquired || seen;
  // A mapped target (a shelf slot) is flown to on the map until its marker comes into view;
  // only a marker that was tracked and then lost counts.
  const bool lost = c.HeldFor(call, memory.target_acquired && !seen, seconds, now);
  if (lost) c.Note("tracking_lost", "marker " + std::to_string(memory.target_marker));
  return lost;
}

}  // namespace

void RegisterMonitorBehaviours(BehaviourRegistry& r) {
  constexpr auto kQuadrotor = Capability::kQuadrotor;
  r.Register(InternalAction(
      "controller_converged", kQuadrotor, "the active controller is within tolerance of its goal",
      {Length("position_tolerance", "the largest position error", 0.05),
       Angle("yaw_tolerance", "the largest heading error", 5.0 * std::numbers::pi / 180.0)},
      &ControllerConverged));
  r.Register(InternalAction(
      note::kControllerCritical, kQuadrotor,
      "the active controller reports a critical status (diverging, saturated, no input)", {},
      &ControllerCritical));
  r.Register(InternalAction(
      "mpc_solver", kQuadrotor,
      "the MPC flies the reference and its solves have ended with this status for a duration",
      {Choice("status", {"converged", "budget_spent", "diverged", "invalid_input"},
              "how the solves ended"),
       Duration("for", "how long the status must last", 0.0)},
      &MpcSolver));
  r.Register(InternalAction(note::kMocapLost, kQuadrotor, "no motion-capture pose for a duration",
                            {Duration("for", "the age of the last pose", 0.3)}, &MocapLost));
  r.Register(InternalAction("landed", kQuadrotor, "on the ground: low height and no vertical speed",
                            {Length("height", "the height under which it counts as ground", 0.05)},
                            &Landed));
  r.Register(InternalAction(
      "tracking_lost", Capability::kArm, "the tracker has been unhealthy or blind for a duration",
      {Duration("for", "how long the target must be out of view", 0.5)}, &TrackingLost));
}

}  // namespace sortie::app
