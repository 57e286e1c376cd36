#include "dsl/event_script.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "dsl/scenario_host.h"
#include "dsl/vector_trace_sink.h"
#include "tests/dsl/sample_missions.h"

namespace sortie::dsl {
namespace {

TEST(ParseLiteral, ConvertsUnitsToSi) {
  std::string error;
  EXPECT_EQ(ParseLiteral("15 cm", &error), Value::Number(0.15, Dimension::kLength));
  EXPECT_EQ(ParseLiteral("30 %", &error)->dimension, Dimension::kRatio);
  EXPECT_DOUBLE_EQ(ParseLiteral("30 %", &error)->number, 0.30);
  EXPECT_DOUBLE_EQ(ParseLiteral("90 deg", &error)->number, std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(ParseLiteral("200 ms", &error)->number, 0.2);
  EXPECT_EQ(ParseLiteral("3", &error), Value::Integer(3));
  EXPECT_EQ(ParseLiteral("-1.5", &error), Value::Number(-1.5));
  EXPECT_EQ(ParseLiteral("true", &error), Value::Boolean(true));
  EXPECT_EQ(ParseLiteral("\"a b\"", &error), Value::String("a b"));
}

TEST(ParseLiteral, RefusesUnknownUnitsAndGarbage) {
  std::string error;
  EXPECT_FALSE(ParseLiteral("3 furlongs", &error));
  EXPECT_EQ(error, "unknown unit 'furlongs' in '3 furlongs'");
  EXPECT_FALSE(ParseLiteral("fast", &error));
}

// An integer that does not fit 64 bits used to be delivered clamped (strtoll): as INT64_MAX.
TEST(ParseLiteral, RefusesAnIntegerOutOfRangeWithItsLine) {
  std::string error;
  EXPECT_EQ(ParseLiteral("9223372036854775807", &error), Value::Integer(INT64_MAX));
  EXPECT_EQ(ParseLiteral("-9223372036854775808", &error), Value::Integer(INT64_MIN));
  EXPECT_EQ(ParseLiteral("+7", &error), Value::Integer(7));
  EXPECT_FALSE(ParseLiteral("9223372036854775808", &error));
  EXPECT_NE(error.find("integer '9223372036854775808' is out of range"), std::string::npos)
      << error;
  EXPECT_FALSE(ParseLiteral("-9223372036854775809", &error));
  EXPECT_FALSE(ParseEventScript(
      "at 1 s Takeoff\nat 2 s PackageFound(id: 99999999999999999999999)\n", "ops.events", &error));
  EXPECT_EQ(error,
            "ops.events:2: integer '99999999999999999999999' is out of range "
            "(-9223372036854775808 to 9223372036854775807)");
}

TEST(ResolveEventCall, ChecksNamesAndTypesOfArguments) {
  const MissionModel model = testing::UavBasicModel();
  std::string error;
  int event = -1;
  std::vector<Value> arguments;
  auto call = ParseEventCall("PositionYaw(yaw: 0 rad, x: 1 m, y: 2 m, z: 50 cm)", &error);
  ASSERT_TRUE(call) << error;
  EXPECT_EQ(ResolveEventCall(model, *call, &event, &arguments), "");
  EXPECT_EQ(event, model.FindEvent("PositionYaw"));
  ASSERT_EQ(arguments.size(), 4u);
  EXPECT_DOUBLE_EQ(arguments[2].number, 0.5);  // parameter order, not written order
  EXPECT_EQ(
      ResolveEventCall(model, *ParseEventCall("PositionYaw(x: 1 m)", &error), &event, &arguments),
      "PositionYaw is missing argument 'y'");
  EXPECT_EQ(ResolveEventCall(
                model, *ParseEventCall("PositionYaw(x: 1 m, y: 1 m, z: 1 m, yaw: 1 m)", &error),
                &event, &arguments),
            "PositionYaw argument 'yaw' must be an angle, got a length");
  EXPECT_EQ(
      ResolveEventCall(model, *ParseEventCall("Takeoff(speed: 1)", &error), &event, &arguments),
      "Takeoff has no parameter 'speed'");
  EXPECT_EQ(ResolveEventCall(model, *ParseEventCall("Fly", &error), &event, &arguments),
            "mission uav_basic declares no event 'Fly'");
}

// 1e999 used to be read (strtod) as infinity and posted as an argument; nan and inf never were
// numbers. Every non-finite value is refused where it is written.
TEST(ParseLiteral, RefusesNumbersThatAreNotFinite) {
  std::string error;
  for (const char* bad :
       {"1e999", "-1e999", "1e999 m", "1e307 min", "nan", "inf", "-inf", "NaN m"}) {
    EXPECT_FALSE(ParseLiteral(bad, &error)) << bad;
  }
  EXPECT_FALSE(ParseLiteral("1e999", &error));
  EXPECT_EQ(error, "number '1e999' is out of range (not a finite number)");
  EXPECT_FALSE(ParseLiteral("1e307 min", &error));
  EXPECT_EQ(error, "number '1e307 min' is out of range (not a finite number)");
  EXPECT_EQ(ParseLiteral("1e308", &error), Value::Number(1e308));
  const auto large = ParseLiteral("1e300 min", &error);
  ASSERT_TRUE(large) << error;
  EXPECT_DOUBLE_EQ(large->number, 6e301);

  EXPECT_FALSE(ParseEventScript("at 1 s Takeoff\nat 2 s PositionYaw(x: 1e999 m, y: 0 m)\n",
                                "ops.events", &error));
  EXPECT_EQ(error, "ops.events:2: number '1e999 m' is out of range (not a finite number)");
  EXPECT_FALSE(ParseEventScript("on enter Hovering PositionYaw(x: nan m)\n", "ops.events", &error));
  EXPECT_EQ(error.rfind("ops.events:1: expected a value", 0), 0u) << error;
}

TEST(EventScript, ReportsSyntaxErrorsWithFileAndLine) {
  std::string error;
  EXPECT_FALSE(ParseEventScript("at 1 s Takeoff\nsoon Land\n", "ops.events", &error));
  EXPECT_EQ(error.rfind("ops.events:2: ", 0), 0u) << error;
  EXPECT_FALSE(ParseEventScript("at 3 m Takeoff\n", "ops.events", &error));
  EXPECT_NE(error.find("duration"), std::string::npos) << error;
}

TEST(EventScriptRunner, PostsTimedAndOnEnterEventsAndRefusesBadOnes) {
  const MissionModel model = testing::UavBasicModel();
  ScriptedHost host;
  ManualClock clock;
  VectorTraceSink sink;
  Interpreter engine(model, host, clock);
  std::string error;
  auto script = ParseEventScript(
      "# operator\n"
      "at 1 s Takeoff\n"
      "at 2 s Fly\n"
      "once on enter Hovering PositionYaw(x: 1 m, y: 0 m, z: 1 m, yaw: 0 deg)\n"
      "on enter ReachingGoal after 0.5 s Land\n",
      "ops.events", &error);
  ASSERT_TRUE(script) << error;
  EventScriptRunner runner(std::move(*script), engine);
  engine.AddSink(sink);
  engine.AddSink(runner);
  engine.Start();
  for (int i = 1; i <= 200; ++i) {
    clock.Set(i * 0.02);
    runner.Poll(clock.Now());
    if (clock.Now() >= 1.5 && engine.state_name() == "TakingOff") {
      engine.Dispatch(model.FindEvent("Completed"));
    }
    engine.Tick();
  }
  EXPECT_EQ(engine.state_name(), "ReachingGoal");  // Land is not accepted there: rejected
  std::vector<std::string> seen;
  for (const auto& r : sink.records()) {
    if (r.kind == TraceRecord::Kind::kFired) seen.push_back(r.event);
    if (r.kind == TraceRecord::Kind::kOperatorRefused) seen.push_back("refused " + r.event);
    if (r.kind == TraceRecord::Kind::kRejected) seen.push_back("rejected " + r.event);
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"Takeoff", "Completed", "PositionYaw", "refused Fly",
                                            "rejected Land"}));
  EXPECT_EQ(runner.pending(), 0u);
}

}  // namespace
}  // namespace sortie::dsl
