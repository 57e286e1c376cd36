// A small robot-agnostic vocabulary for the language's unit tests (the robot's own vocabulary is
// declared in app/ and tested there).
#pragma once

#include "dsl/vocabulary.h"

namespace sortie::dsl::testing {

inline Vocabulary TestVocabulary() {
  const auto number = [](std::string name, Dimension dimension,
                         std::optional<Value> default_value = std::nullopt) {
    return Parameter{std::move(name), ValueType::kNumber, dimension, std::move(default_value), {}};
  };
  const auto typed = [](std::string name, ValueType type,
                        std::optional<Value> default_value = std::nullopt) {
    return Parameter{std::move(name), type, Dimension::kNone, std::move(default_value), {}};
  };
  Vocabulary v;
  v.Add({"start", BehaviourKind::kAction, {}, "start the task", true});
  v.Add({"stop", BehaviourKind::kAction, {}, "stop everything", false});
  v.Add({"move",
         BehaviourKind::kAction,
         {number("distance", Dimension::kLength),
          number("speed", Dimension::kSpeed, Value::Number(1.0, Dimension::kSpeed))},
         "move forward",
         true});
  v.Add({"turn", BehaviourKind::kAction, {number("angle", Dimension::kAngle)}, "turn", false});
  v.Add({"say", BehaviourKind::kAction, {typed("text", ValueType::kString)}, "speak", false});
  v.Add({"set_mode",
         BehaviourKind::kAction,
         {typed("mode", ValueType::kInteger),
          typed("verbose", ValueType::kBoolean, Value::Boolean(false)),
          typed("gain", ValueType::kNumber, Value::Number(1.0))},
         "select a mode",
         false});
  v.Add({"ready", BehaviourKind::kGuard, {}, "ready to go", false});
  v.Add(
      {"level_above", BehaviourKind::kGuard, {number("level", Dimension::kRatio)}, "level", false});
  v.Add(
      {"close_to", BehaviourKind::kGuard, {number("distance", Dimension::kLength)}, "near", false});
  v.Add({"done", BehaviourKind::kInternalAction, {}, "task done", false});
  v.Add({"failed", BehaviourKind::kInternalAction, {}, "task failed", false});
  v.Add({"elapsed",
         BehaviourKind::kInternalAction,
         {number("for", Dimension::kTime, Value::Number(1.0, Dimension::kTime))},
         "time passed",
         false});
  v.Add({"level_below",
         BehaviourKind::kInternalAction,
         {number("level", Dimension::kRatio)},
         "level low",
         false});
  return v;
}

// A clean mission over TestVocabulary exercising every construct (no diagnostics at all).
inline const char* kCleanMission = R"(# a clean mission
mission clean
robot test_bot
world "worlds/empty.toml"
tick 20 Hz
initial Idle

operator event Go
operator abort event Abort
event Done
event Failed
event Low
operator event Position(x: m, yaw: rad, id: int)

airborne group busy = Working, Backing
safe state Idle {
  entry stop
}
state Working {
  entry say("working"), set_mode(mode: 2, verbose: true)
  exit stop
  while level_below(10 %) => Low
  while done => Done
  while failed => Failed
  timeout 1.5 min => Abort
}
state Backing {
  while done => Done
  timeout 500 ms => Abort
}
final state Finished

Idle    --Go-->       Working [ready && !level_above(90 %) || close_to(20 cm)] / move(2 m, speed: 50 cm/s)
Working --Done-->     Finished
Working --Failed-->   Backing / turn(angle: 90 deg)
  retry 2 then Idle
Working --Position--> internal / stop
Backing --Done-->     Working / start
any busy --Abort-->   Idle / stop
any      --Low-->     Idle
)";

}  // namespace sortie::dsl::testing
