// Behaviours run one at a time against the simulated drivers and the real robot system, without
// a mission or a trial (tests/app/behaviours/behaviour_harness.h).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>

#include "tests/app/behaviours/behaviour_harness.h"

namespace sortie::app {
namespace {

using testing::BehaviourHarness;

const BehaviourDefinition& Def(const char* name) {
  const BehaviourDefinition* definition = RobotBehaviours().Find(name);
  EXPECT_NE(definition, nullptr) << name;
  return *definition;
}

void SetArgument(dsl::BehaviourCall& call, const BehaviourDefinition& definition, const char* name,
                 dsl::Value value) {
  const int index = definition.ParameterIndex(name);
  ASSERT_GE(index, 0) << name;
  call.arguments[index] = value;
}

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// Takes off, servoes on the closest package's marker with the given yaw offset, flies 12 s, and
// returns the vehicle's heading.
std::optional<double> HeadingAfterServoToMarker(double yaw_offset) {
  BehaviourHarness harness;
  harness.TakeOff();
  const auto marker = harness.context().ClosestVisiblePackage();
  EXPECT_TRUE(marker.has_value()) << "no package in view after take-off";
  if (!marker) return std::nullopt;
  const BehaviourDefinition& servo = Def("visual_servo_to_marker");
  dsl::BehaviourCall call = BehaviourHarness::CallWithDefaults(servo);
  SetArgument(call, servo, "marker", dsl::Value::Integer(*marker));
  SetArgument(call, servo, "dz", dsl::Value::Number(0.8, dsl::Dimension::kLength));
  SetArgument(call, servo, "yaw", dsl::Value::Number(yaw_offset, dsl::Dimension::kAngle));
  harness.Run(servo, call);
  EXPECT_EQ(harness.robot().uav_mode(), UavMode::kVisualServo);
  harness.RunFor(12.0);
  return harness.robot().vehicle().yaw();
}

TEST(ServoingBehaviours, YawOfVisualServoToMarkerTurnsTheFlownHeading) {
  const double thirty = 30.0 * std::numbers::pi / 180.0;
  const auto straight = HeadingAfterServoToMarker(0.0);
  const auto turned = HeadingAfterServoToMarker(thirty);
  ASSERT_TRUE(straight && turned);
  // The servo descends until the marker leaves the top of the image; the goal then rests on the
  // last filtered sightings, which the turned vehicle sees 30 deg and more off its axis, where a
  // 5 cm marker's orientation is good to a few degrees (measured: 34.4 deg against 30).
  EXPECT_NEAR(WrapAngle(*turned - *straight), thirty, 6.0 * std::numbers::pi / 180.0)
      << "heading " << *straight << " rad with yaw 0, " << *turned << " rad with yaw 30 deg";
}

TEST(ServoingBehaviours, YawOfVisualServoPrePickTurnsTheFlownHeading) {
  const double thirty = 30.0 * std::numbers::pi / 180.0;
  double heading[2] = {0.0, 0.0};
  for (int i = 0; i < 2; ++i) {
    BehaviourHarness harness;
    harness.TakeOff();
    const BehaviourDefinition& servo = Def("visual_servo_pre_pick");
    dsl::BehaviourCall call = BehaviourHarness::CallWithDefaults(servo);
    SetArgument(call, servo, "yaw", dsl::Value::Number(i * thirty, dsl::Dimension::kAngle));
    harness.Run(servo, call);
    ASSERT_EQ(harness.robot().uav_mode(), UavMode::kVisualServo);
    harness.RunFor(12.0);
    heading[i] = harness.robot().vehicle().yaw();
  }
  EXPECT_NEAR(WrapAngle(heading[1] - heading[0]), thirty, 3.0 * std::numbers::pi / 180.0);
}

TEST(FlightBehaviours, TakeoffClimbsAndGoToRelativeFliesTheOffset) {
  BehaviourHarness harness;
  EXPECT_EQ(harness.hardware().autopilot().State().mode, hw::FlightMode::kLanded);
  harness.TakeOff();
  EXPECT_TRUE(harness.context().memory().airborne_commanded);
  EXPECT_GT(harness.context().Height(), 0.8);
  const Eigen::Vector3d start = harness.robot().vehicle().position;
  const BehaviourDefinition& go = Def("go_to_relative");
  dsl::BehaviourCall call = BehaviourHarness::CallWithDefaults(go);
  SetArgument(call, go, "dx", dsl::Value::Number(0.5, dsl::Dimension::kLength));
  harness.Run(go, call);
  harness.RunFor(10.0);
  const Eigen::Vector3d moved = harness.robot().vehicle().position - start;
  EXPECT_NEAR(moved.x(), 0.5, 0.05);
  EXPECT_NEAR(moved.y(), 0.0, 0.05);
  EXPECT_NEAR(moved.z(), 0.0, 0.05);
}

TEST(FlightBehaviours, GuardsReadTheRobotAndInternalActionsFireOnIt) {
  BehaviourHarness harness;
  const BehaviourDefinition& above = Def("altitude_above");
  dsl::BehaviourCall call = BehaviourHarness::CallWithDefaults(above, /*fallback=*/0.5);
  std::vector<dsl::Value> raised;
  const Arguments arguments(above, call);
  EXPECT_FALSE(above.internal_action(harness.context(), arguments, call, harness.now(), raised));
  harness.TakeOff();
  EXPECT_TRUE(above.internal_action(harness.context(), arguments, call, harness.now(), raised));

  const BehaviourDefinition& battery = Def("battery_above");
  dsl::BehaviourCall low = BehaviourHarness::CallWithDefaults(battery, 0.3);
  dsl::BehaviourCall full = BehaviourHarness::CallWithDefaults(battery, 1.01);
  const BehaviourContext& context = harness.context();
  EXPECT_TRUE(battery.guard(context, Arguments(battery, low), {}));
  EXPECT_FALSE(battery.guard(context, Arguments(battery, full), {}));
}

TEST(PackageBehaviours, ObjectDetectedFiresOnceAPackageHasBeenInViewForItsDuration) {
  BehaviourHarness harness;
  harness.TakeOff();
  const BehaviourDefinition& detected = Def("object_detected");
  const dsl::BehaviourCall call = BehaviourHarness::CallWithDefaults(detected);  // for: 0.5 s
  const Arguments arguments(detected, call);
  std::vector<dsl::Value> raised;
  // Polled every tick (50 Hz): it fires once the package has been in view for 0.5 s.
  int polls = 0;
  bool fired = false;
  while (!fired && polls < 100) {
    fired = detected.internal_action(harness.context(), arguments, call, harness.now(), raised);
    ++polls;
    harness.RunFor(0.02);
  }
  EXPECT_TRUE(fired);
  EXPECT_GE(polls, 25);  // 0.5 s at 50 Hz, plus the first poll
  EXPECT_LE(polls, 27);
}

}  // namespace
}  // namespace sortie::app
