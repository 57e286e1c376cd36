// Operator event scripts (`sortie run --events FILE`, and `post` lines of scenarios): events with
// typed, unit-carrying arguments written as text, posted at a mission time or on entering a state.
//
//   # comments run to the end of the line
//   at 3.5 s Takeoff
//   at 10 s PositionGoal(x: 1 m, y: 0 m, z: 1.5 m, yaw: 90 deg)
//   on enter Hovering StartPicking            # each time Hovering is entered
//   on enter Hovering after 2 s Land          # 2 s of mission time after each entry
//   once on enter Hovering StartPicking       # the first entry only
//
// Units are the mission language's (dsl/parser.h FindUnit: m, cm, mm, s, ms, min, Hz, %, rad,
// deg, ...), converted to SI. A syntax error is reported when the script is read; CheckEventScript
// finds a state or event the mission does not have, or arguments that do not match (the checker
// runs it on an `operator` section, `sortie run` on an `--events` file, both before anything
// runs). A call posted unchecked (PostEventCall) that does not match is refused when it is due:
// Engine::RefuseOperatorEvent records kOperatorRefused with the reason and the run goes on.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dsl/interpreter.h"
#include "dsl/mission_model.h"
#include "dsl/trace.h"

namespace sortie::dsl {

// `Name` or `Name(param: literal, ...)` with literals as ParseLiteral reads them.
struct EventCall {
  std::string name;
  std::vector<std::pair<std::string, Value>> arguments;  // as written, by name
};

// "1.5 m" (-> 1.5, kLength), "30 %" (-> 0.30, kRatio), "90 deg" (-> pi/2, kAngle), "3" (integer),
// "2.5" (number), "true", "\"text\"". nullopt and `error` set for anything else, including a
// number that is not finite (1e999, or 1e307 min once in SI; nan and inf are not numbers here).
std::optional<Value> ParseLiteral(std::string_view text, std::string* error);
std::optional<EventCall> ParseEventCall(std::string_view text, std::string* error);

// Matches a call against the mission: on success sets `event` and `arguments` (in parameter
// order) and returns ""; otherwise the reason ("mission M declares no event 'X'", "PositionGoal
// is missing argument 'yaw'", "... has no parameter 'w'", "... must be a length, got an angle").
std::string ResolveEventCall(const MissionModel& model, const EventCall& call, int* event,
                             std::vector<Value>* arguments);

// Resolves and posts (or refuses, recording kOperatorRefused); returns the refusal or "".
std::string PostEventCall(Engine& engine, const EventCall& call);

struct ScriptEntry {
  enum class Trigger { kAt, kOnEnter };
  Trigger trigger = Trigger::kAt;
  double time = 0.0;   // kAt: mission time, s
  std::string state;   // kOnEnter
  double delay = 0.0;  // kOnEnter: `after D`
  bool once = false;   // kOnEnter: first entry only
  EventCall call;
  int line = 0;
};

struct EventScript {
  std::vector<ScriptEntry> entries;  // in file order
};

// Parses a script; on a syntax error returns nullopt with "FILE:LINE: reason" in `error`.
// Negative or non-finite times and delays are syntax errors.
std::optional<EventScript> ParseEventScript(std::string_view text, const std::string& file,
                                            std::string* error);

// One thing wrong with a script against a mission, found before the run: an undeclared event
// (E011), an unknown state (E010), arguments that do not match (E043). `line` is the entry's
// line, `text` the offending word (to locate it in the line).
struct ScriptProblem {
  std::string code;
  int line = 0;
  std::string text;
  std::string message;
  std::string hint;
};
std::vector<ScriptProblem> CheckEventScript(const MissionModel& model, const EventScript& script);

// Plays a script into an engine. Add it as a sink of the engine (it watches state entries) and
// call Poll(now) from the engine thread before each Tick.
class EventScriptRunner final : public TraceSink {
 public:
  EventScriptRunner(EventScript script, Engine& engine);
  void Record(const TraceRecord& record) override;
  // Posts every entry due at or before `now` (timed entries in time order, then delayed
  // on-enter entries in the order they were scheduled).
  void Poll(double now);
  // Entries not yet played (timed ones; on-enter entries never finish).
  std::size_t pending() const;

 private:
  struct Due {
    double time;
    std::size_t entry;
  };
  EventScript script_;
  Engine& engine_;
  std::vector<bool> done_;
  std::vector<Due> delayed_;
};

}  // namespace sortie::dsl
