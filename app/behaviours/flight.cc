// Flight behaviours (Table 6.1): take-off and landing on the autopilot, position goals flown by
// the trajectory tracker on a rest-to-rest polynomial (§6.3.3), the home pose, the choice of
// tracker, and the height and battery conditions.
#include <algorithm>
#include <string>

#include "app/behaviours/behaviour_context.h"
#include "app/behaviours/behaviour_notes.h"
#include "app/behaviours/behaviour_registry.h"

namespace sortie::app {

namespace {

constexpr auto kQuadrotor = Capability::kQuadrotor;

// --- Actions -----------------------------------------------------------------------------------

// The autopilot climbs to its own take-off height (a driver setting, hw/sim/sim_autopilot.h); a
// mission waits for the height it needs with altitude_above. (The vocabulary once declared a
// `height` parameter here that nothing read: it is gone rather than silently ignored.)
void Takeoff(BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  c.robot().autopilot().EnableComputerControl();
  const hw::CommandResult result = c.robot().autopilot().Takeoff();
  c.memory().airborne_commanded = result == hw::CommandResult::kAccepted;
  c.Note("takeoff", std::string(hw::ToString(result)));
}

void Land(BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  c.robot().AbortUav();
  c.Note("land", std::string(hw::ToString(c.robot().autopilot().Land())));
}

void SetPositionGoal(BehaviourContext& c, const Arguments&, dsl::EventArguments event) {
  if (event.size() < 4) {
    c.Note("set_position_goal", "refused: the triggering event carries no (x, y, z, yaw)");
    return;
  }
  const Eigen::Vector3d goal(event[0].number, event[1].number, event[2].number);
  const bool started = c.robot().FlyTo(goal, event[3].number, c.Now());
  c.Note("set_position_goal", FormatVector(goal) + (started ? "" : " (refused)"));
}

void GoTo(BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  const Eigen::Vector3d goal(a.Number("x"), a.Number("y"), a.Number("z"));
  const bool started = c.robot().FlyTo(goal, a.Number("yaw"), c.Now());
  c.Note("go_to", FormatVector(goal) + (started ? "" : " (refused)"));
}

void GoToRelative(BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  const Eigen::Vector3d goal = c.robot().vehicle().position +
                               Eigen::Vector3d(a.Number("dx"), a.Number("dy"), a.Number("dz"));
  const double yaw = c.robot().vehicle().yaw() + a.Number("dyaw");
  const bool started = c.robot().FlyTo(goal, yaw, c.Now());
  c.Note("go_to_relative", FormatVector(goal) + (started ? "" : " (refused)"));
}

// A route (issue 15): follow_route flies to its first waypoint, next_waypoint to the following
// one; waypoints_left says whether there is one. A route of N waypoints is one loop of states.
void FlyToWaypoint(BehaviourContext& c, const char* who) {
  const MissionMemory& m = c.memory();
  if (m.route_index < 0 || m.route_index >= static_cast<int>(m.route.size())) {
    c.Note(who, "refused: no waypoint left on the route");
    return;
  }
  const Eigen::Vector4d& w = m.route[static_cast<std::size_t>(m.route_index)];
  const bool started = c.robot().FlyTo(w.head<3>(), w[3], c.Now());
  c.Note(who, "waypoint " + std::to_string(m.route_index + 1) + " of " +
                  std::to_string(m.route.size()) + " " + FormatVector(w.head<3>()) +
                  (started ? "" : " (refused)"));
}

void FollowRoute(BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  MissionMemory& m = c.memory();
  m.route.clear();
  for (const dsl::Value& item : a.List("route")) {
    if (item.items.size() != 4) continue;  // the checker gives (x, y, z, yaw) tuples only
    m.route.emplace_back(item.items[0].number, item.items[1].number, item.items[2].number,
                         item.items[3].number);
  }
  m.route_index = 0;
  FlyToWaypoint(c, "follow_route");
}

void NextWaypoint(BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  if (c.memory().route_index >= 0) ++c.memory().route_index;
  FlyToWaypoint(c, "next_waypoint");
}

bool WaypointsLeft(const BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  const MissionMemory& m = c.memory();
  return m.route_index >= 0 && m.route_index + 1 < static_cast<int>(m.route.size());
}

void StoreHome(BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  const auto& vehicle = c.robot().vehicle();
  c.memory().home = Eigen::Vector4d(vehicle.position.x(), vehicle.position.y(),
                                    vehicle.position.z(), vehicle.yaw());
  c.Note("store_home", FormatVector(vehicle.position) + " yaw " + FormatNumber(vehicle.yaw()));
}

void GoHome(BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  const double height = a.Number("height");
  const auto& home = c.memory().home;
  if (!home) {
    c.Note("go_home", "refused: no home stored");
    return;
  }
  // The stored home, but never lower than `height` above the take-off point.
  const Eigen::Vector3d goal(home->x(), home->y(),
                             std::max(home->z(), c.memory().ground_height + height));
  const bool started = c.robot().FlyTo(goal, home->w(), c.Now());
  c.Note("go_home", FormatVector(goal) + (started ? "" : " (refused)"));
}

void AbortControllers(BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  c.robot().AbortUav();
  c.memory().target_kind = ServoTarget::kNone;
  c.Note(note::kAbortControllers, "hovering on the autopilot");
}

void HoldPosition(BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  c.robot().AbortUav();
  c.Note("hold_position", FormatVector(c.robot().vehicle().position));
}

void UseController(BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  // The checker admits only the declared choices; a hand-built call gets a note, no change.
  const std::string& name = a.Text("name");
  const auto controller = ParseTrackingController(name);
  if (!controller) {
    c.Note("use_controller",
           "unknown controller '" + name + "', keeping " +
               std::string(TrackingControllerName(c.robot().tracking_controller())));
    return;
  }
  c.robot().set_tracking_controller(*controller);
  c.Note("use_controller", name);
}

// --- Guards ------------------------------------------------------------------------------------

bool BatteryAbove(const BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  return c.robot().battery_fraction() > a.Number("level");
}

bool AltitudeAtLeast(const BehaviourContext& c, const Arguments& a, dsl::EventArguments) {
  const double height = a.Number("height");
  return c.robot().vehicle_valid() && c.Height() >= height;
}

bool GoalValid(const BehaviourContext& c, const Arguments&, dsl::EventArguments event) {
  if (event.size() < 3) return false;
  const Eigen::Vector3d goal(event[0].number, event[1].number, event[2].number);
  const bool inside = goal.allFinite() && c.GoalInsideRoom(goal);
  const bool clear = inside && c.PathClear(goal);
  c.Note("goal_valid", FormatVector(goal) + (inside ? "" : " outside the room") +
                           (inside && !clear ? " path blocked" : ""));
  return inside && clear;
}

bool HomeStored(const BehaviourContext& c, const Arguments&, dsl::EventArguments) {
  return c.memory().home.has_value();
}

// --- Internal actions --------------------------------------------------------------------------

bool AltitudeAbove(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall&, double,
                   std::vector<dsl::Value>&) {
  const double height = a.Number("height");
  return c.robot().vehicle_valid() && c.Height() > height;
}

bool AltitudeBelow(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall&, double,
                   std::vector<dsl::Value>&) {
  const double height = a.Number("height");
  return c.robot().vehicle_valid() && c.Height() < height;
}

bool BatteryBelow(BehaviourContext& c, const Arguments& a, const dsl::BehaviourCall&, double,
                  std::vector<dsl::Value>&) {
  const bool below = c.robot().battery_fraction() < a.Number("level");
  if (below) c.Note("battery_below", FormatNumber(100.0 * c.robot().battery_fraction()) + " %");
  return below;
}

}  // namespace

void RegisterFlightBehaviours(BehaviourRegistry& r) {
  r.Register(Action("takeoff", kQuadrotor,
                    "arm the motors and climb to the autopilot's take-off height", {}, &Takeoff,
                    /*waits_for_outcome=*/true));
  r.Register(Action("land", kQuadrotor, "descend at the landing speed and disarm on touchdown", {},
                    &Land, true));
  r.Register(Action("set_position_goal", kQuadrotor,
                    "fly to the (x, y, z, yaw) carried by the triggering event (PositionGoal)", {},
                    &SetPositionGoal, true));
  r.Register(
      Action("go_to", kQuadrotor, "fly to a fixed position and yaw in the world frame",
             {Length("x", "goal x in the world frame"), Length("y", "goal y in the world frame"),
              Length("z", "goal z in the world frame"),
              Angle("yaw", "goal heading in the world frame", 0.0)},
             &GoTo, true));
  r.Register(
      Action("go_to_relative", kQuadrotor,
             "fly to a waypoint offset from the current pose (world-aligned axes)",
             {Length("dx", "offset along world x", 0.0), Length("dy", "offset along world y", 0.0),
              Length("dz", "offset along world z", 0.0), Angle("dyaw", "heading change", 0.0)},
             &GoToRelative, true));
  r.Register(Action("follow_route", kQuadrotor,
                    "fly a route: to its first waypoint now, to the next on next_waypoint",
                    {WaypointList("route", "the waypoints (x, y, z, yaw), world frame")},
                    &FollowRoute, true));
  r.Register(Action("next_waypoint", kQuadrotor, "fly to the next waypoint of the route", {},
                    &NextWaypoint, true));
  r.Register(Guard("waypoints_left", kQuadrotor,
                   "the route has a waypoint after the one flown to last", {}, &WaypointsLeft));
  r.Register(Action("store_home", kQuadrotor, "remember the current pose as the home pose", {},
                    &StoreHome));
  r.Register(Action("go_home", kQuadrotor, "fly back to the stored home pose (packages in view)",
                    {Length("height", "the least height above the take-off point", 1.0)}, &GoHome,
                    true));
  r.Register(Action(note::kAbortControllers, kQuadrotor,
                    "stop every active controller; the autopilot holds position (hover)", {},
                    &AbortControllers));
  r.Register(Action("hold_position", kQuadrotor,
                    "hover at the current position with the position loop", {}, &HoldPosition));
  r.Register(
      Action("use_controller", kQuadrotor,
             "track the following references with the acceleration controller (6.1)-(6.6), "
             "the Stagewise-Newton MPC (section 6.3.2) on the quadrotor model (4.1), or the "
             "MPC on the aerial-manipulator model (5.2)-(5.8)",
             {Choice("name", {"acceleration", "mpc", "mpc_manipulator"}, "the trajectory tracker")},
             &UseController));

  r.Register(Guard("battery_above", kQuadrotor, "battery charge is above a level",
                   {Fraction("level", "the charge that must be exceeded")}, &BatteryAbove));
  r.Register(Guard("altitude_at_least", kQuadrotor, "height above ground is at least a value",
                   {Length("height", "the least height above the take-off ground")},
                   &AltitudeAtLeast));
  r.Register(Guard("goal_valid", kQuadrotor,
                   "the triggering event's goal lies inside the geofence and clear of obstacles",
                   {}, &GoalValid));
  r.Register(Guard("home_stored", kQuadrotor, "a home pose has been stored", {}, &HomeStored));

  r.Register(InternalAction("altitude_above", kQuadrotor, "height above ground exceeds a value",
                            {Length("height", "the height above the take-off ground")},
                            &AltitudeAbove));
  r.Register(InternalAction("altitude_below", kQuadrotor, "height above ground is below a value",
                            {Length("height", "the height above the take-off ground")},
                            &AltitudeBelow));
  r.Register(InternalAction("battery_below", kQuadrotor, "battery charge fell below a level",
                            {Fraction("level", "the charge it fires under")}, &BatteryBelow));
}

}  // namespace sortie::app
