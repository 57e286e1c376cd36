// The one door through which engines (the interpreter and the generated Boost.MSM machines) reach
// behaviours. The engine knows behaviours only as checked calls (BehaviourCall: vocabulary id plus
// arguments in signature order, SI units); the host — the robot's behaviour library in app/, or a
// scripted host in tests and scenarios — decides what they do.
//
// Every method is called on the engine's thread, synchronously, while an event is being processed
// or during Tick(). Implementations must not block for long: they start things and report on them.
// The hot path is one virtual call per behaviour; no allocation is required of either side.
#pragma once

#include <span>
#include <vector>

#include "dsl/mission_model.h"

namespace sortie::dsl {

// The arguments of the event being processed, in the event's parameter order (empty for events
// without parameters, and for entry actions run at start-up).
using EventArguments = std::span<const Value>;

class BehaviourHost {
 public:
  virtual ~BehaviourHost() = default;

  // An action: entry, exit or transition action. `call.behaviour` is its vocabulary id.
  virtual void RunAction(const BehaviourCall& call, EventArguments event_arguments) = 0;

  // One guard behaviour of a row's guard expression (the engine combines them with && || !).
  virtual bool EvaluateGuard(const BehaviourCall& call, EventArguments event_arguments) = 0;

  // Polls an internal action (`while CALL => Event`) of the active state, once per tick.
  // `now` is the mission clock. Returns true to raise the event; an event with parameters must
  // then receive its arguments in `event_arguments` (cleared by the engine before the call;
  // they are checked against the event's parameters and a mismatch is refused, not run).
  virtual bool PollInternalAction(const BehaviourCall& call, double now,
                                  std::vector<Value>& event_arguments) = 0;
};

}  // namespace sortie::dsl
