// A small mission for the console's tests, over the language's test vocabulary
// (tests/dsl/test_vocabulary.h), run by the interpreter with a ScriptedHost on a manual clock, and
// a LiveFeed computed from mission time. It is a test fixture, not the robot: the feed's values
// are a first-order approach of the pose to the reference, there to be published and decoded.
#pragma once

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/console/live_feed.h"
#include "dsl/checker.h"
#include "dsl/clock.h"
#include "dsl/dot_export.h"
#include "dsl/interpreter.h"
#include "dsl/scenario_host.h"
#include "tests/dsl/test_vocabulary.h"

namespace sortie::console::testing {

inline const char* kConsoleMission = R"(# the console tests' mission
mission console_demo
robot test_bot
tick 20 Hz
initial Landed

operator event Takeoff
operator event PositionGoal(x: m, z: m)
operator abort event Abort
operator event ManualOverride
event Done

safe state Landed
state TakingOff {
  timeout 2 s => Done
}
state Hovering
state Reaching {
  timeout 3 s => Done
}
state Manual
airborne group flying = TakingOff, Hovering, Reaching

Landed    --Takeoff-->      TakingOff [ready] / start
TakingOff --Done-->         Hovering
Hovering  --PositionGoal--> Reaching / move(1 m)
Reaching  --Done-->         Hovering
any flying --Abort-->       Landed / stop
any       --ManualOverride--> Manual / stop
Manual    --Abort-->        Landed / stop
)";

inline dsl::MissionModel ConsoleMissionModel() {
  const dsl::CheckResult result = dsl::CheckMissionText(kConsoleMission, "console_demo.mission",
                                                        dsl::testing::TestVocabulary());
  if (!result.ok()) {
    std::string text;
    for (const auto& diagnostic : result.diagnostics) text += dsl::FormatDiagnostic(diagnostic);
    throw std::runtime_error("the console fixture mission does not check:\n" + text);
  }
  return *result.model;
}

inline std::string ConsoleMissionDot(const dsl::MissionModel& model) {
  return dsl::MissionToDot(model, dsl::testing::TestVocabulary());
}

// The fixture's feed at mission time `t` while in `state`.
inline LiveFeed FixtureFeed(double t, const std::string& state) {
  LiveFeed feed;
  feed.time = t;
  const bool airborne = state != "Landed" && state != "Manual";
  feed.reference = Pose{state == "Reaching" ? 1.0 : 0.0, 0.0, airborne ? 1.5 : 0.0, 0.0};
  const double approach = 1.0 - std::exp(-t);  // a smooth, deterministic path
  feed.pose = Pose{feed.reference.x * approach, 0.0, feed.reference.z * approach, 0.0};
  feed.health.battery_ratio = std::max(0.0, 1.0 - t / 600.0);
  feed.health.battery_voltage = 12.6 - t / 200.0;
  feed.health.controller = airborne ? "position: tracking" : "idle";
  feed.health.gripper = "open";
  feed.health.tracker = "no target";
  feed.health.drivers = {{"driver:imu", true, "200 Hz"}, {"driver:motors", true, "armed"}};
  feed.command = {{"thrust", airborne ? 14.7 : 0.0, "N"}, {"roll", 0.0, "rad"}};
  feed.scene = {
      {SceneObject::Kind::kRobot, "robot", feed.pose, 0.4, 0.4, 0.1, state},
      {SceneObject::Kind::kPackage, "package_1", Pose{1.0, 0.5, 0.05, 0.0}, 0.1, 0.1, 0.1, ""},
      {SceneObject::Kind::kSlot, "slot_1", Pose{2.0, 0.0, 1.0, 0.0}, 0.2, 0.2, 0.02, "empty"},
  };
  return feed;
}

}  // namespace sortie::console::testing
