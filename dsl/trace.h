// The trace of a running mission: everything an engine does, as plain records delivered to
// pluggable sinks (text now; the sqlite trial database in app/). Nothing is silently dropped:
// an event no row accepts is a kRejected record with its reason.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dsl/mission_model.h"

namespace sortie::dsl {

// The result of one guard behaviour evaluated while trying a row.
struct GuardResult {
  std::string call;  // the guard's name as written
  bool passed = false;
  friend bool operator==(const GuardResult&, const GuardResult&) = default;
};

struct TraceRecord {
  enum class Kind {
    kFired,            // a row fired: from --event--> to
    kRejected,         // an event no row accepted: `reason` says why
    kInternalAction,   // an internal action fired its event (the event follows as kFired/kRejected)
    kTimeout,          // a state's timeout raised its event
    kRetryExhausted,   // a retry row's counter was spent; the fallback was taken
    kOperatorRefused,  // an operator event was refused before queueing (undeclared, bad args)
    kFinal,            // a final state was entered: the run ends
    kNote,             // a behaviour recorded a value it decided on (name = value); the engine's
                       // start is the note `event` = "started", `to` = the initial state
  };
  Kind kind = Kind::kFired;
  std::uint64_t sequence = 0;  // 0, 1, 2, ... within one run
  double time = 0.0;           // mission clock, s
  std::string from;            // state names ("" when not applicable)
  std::string event;
  std::vector<Value> event_arguments;
  std::string to;
  int transition = -1;              // row index in MissionModel::transitions, -1 if none
  std::vector<GuardResult> guards;  // every guard evaluated for this event, in order
  std::string reason;               // kRejected: "no row for EVENT in STATE" or "guard G blocked"
  std::string detail;               // free text: internal action name, note value, retry counter...

  friend bool operator==(const TraceRecord&, const TraceRecord&) = default;
};

// Receives records in order, on the thread that runs the engine.
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void Record(const TraceRecord& record) = 0;
};

}  // namespace sortie::dsl
