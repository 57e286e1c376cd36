// The narrow interface between dsl::Engine and the Boost.MSM machines that `sortie compile`
// generates. Written in C++17 with no other project includes on purpose: Boost 1.74's MSM back
// end does not compile as C++20 (a template-id constructor declarator, CWG 2237), so generated
// translation units are compiled as C++17 and see only this header.
#pragma once

#include <memory>

namespace sortie::dsl {

// What a dispatcher calls while processing one event; dsl::Engine implements it. Indices are
// into the MissionModel the machine was generated from (see Engine in dsl/interpreter.h for the
// meaning of each hook).
class EngineHooks {
 public:
  virtual bool EvaluateGuard(int transition, int call) = 0;
  virtual bool TryRow(int transition, bool guard_passed) = 0;
  virtual bool TakeExhausted(int transition) = 0;
  virtual void ExitState(int state) = 0;
  virtual void RunActions(int transition) = 0;
  // The `retry ... then F / actions` of row `transition`, on the way to its fallback.
  virtual void RunFallbackActions(int transition) = 0;
  virtual void EnterState(int state) = 0;
  // The leaf that row `transition` enters (fallback: its `retry ... then F` fallback), decided
  // when TryRow accepted the row (or found its retries spent) in the event being processed: a
  // composite target with shallow history resumes its last active sub-state. -1 if `transition`
  // is not the row being taken. Appended last: machines generated before it keep their vtable.
  virtual int TargetLeaf(int transition, bool fallback) = 0;

 protected:
  ~EngineHooks() = default;
};

// A generated machine: chooses rows, calls back through EngineHooks.
class MsmDispatcher {
 public:
  virtual ~MsmDispatcher() = default;
  virtual void Start() = 0;              // enters the initial state
  virtual void Dispatch(int event) = 0;  // processes one event
};

// One compiled-in machine, as listed in the table app/ builds from missions/.
struct CompiledMachine {
  const char* mission = nullptr;      // MissionModel::name
  const char* fingerprint = nullptr;  // ModelFingerprint of the model it was generated from
  std::unique_ptr<MsmDispatcher> (*make)(EngineHooks& hooks) = nullptr;
};

}  // namespace sortie::dsl
