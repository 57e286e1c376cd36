// The executive: runs a checked MissionModel as a state machine.
//
// `Engine` holds everything both engines share — the event queue, the run-to-completion loop,
// entry/exit/transition actions, internal actions and timeouts, retry counters, and the trace —
// and leaves one decision to its subclasses: which row of (active state, event) fires.
// `Interpreter` decides from the MissionModel's dispatch table at run time; the machines that
// `sortie compile` generates (dsl/msm_generator.h) decide through a Boost.MSM transition table
// and call the same hooks, so both produce the same trace for the same inputs.
//
// Semantics (docs/engine.md is the user-facing statement):
//  * Run to completion. An event is processed entirely (guards, exit actions, transition actions,
//    entry actions) before the next one starts. Events posted meanwhile — from actions, sinks or
//    other threads — wait in one FIFO queue.
//  * Rows for (state, event) are tried in `MissionModel::dispatch` order (the state's own rows in
//    file order, then group and `any` rows in file order); guards are evaluated left to right with
//    short-circuit; the first row whose guard passes fires.
//  * External row: exit actions of the source, then the row's actions, then entry actions of the
//    target (also when target == source). Internal row: the row's actions only; the state, its
//    entry time and its timeout are unchanged.
//  * An event no row accepts is recorded as kRejected with the reason: "no row for E in S", or
//    "guard G blocked" for each row whose guard failed (joined by "; "). After a final state is
//    entered every event is rejected with "run ended in final state S".
//  * Tick(): drains the queue; then polls the internal actions of the active state and of every
//    composite enclosing it — outermost composite first, each in file order — and the first that
//    fires raises its event (processed at once, to completion); then checks the timeouts of the
//    states active at that point, outermost first: the first due one (`now - entry time of its
//    state >= seconds`, once per entry of that state) is raised; at most one timeout per tick.
//  * Hierarchy: the active state is a leaf. A row's effects are scoped by the innermost composite
//    D that strictly encloses both the row's source (the state it is written on; for group and
//    `any` rows the active leaf) and the state it names as target: exit actions run from the
//    active leaf outwards up to D (exclusive), then the row's actions, then entry actions from
//    below D inwards down to the target leaf (a composite target enters its initial sub-states).
//  * Shallow history: a composite declared `history` that is entered as a row's (or fallback's)
//    target — the composite itself, not one of its sub-states — enters the direct sub-state that
//    was entered last inside it (the one active when it was last exited), and that sub-state, if
//    composite, is entered the same way (its history, else its initial sub-state); on the first
//    entry it enters its initial sub-state. The leaf is decided when the row is accepted
//    (TargetLeaf), before any exit runs. Nothing resets history but a new engine: leaving for a
//    final state, an abort or a fallback keep it.
//  * `raise E` in a row's (or a fallback's) actions queues E after the row's actions: it is
//    processed after the current event completes.
//  * Retries (`retry N then F` on a row): when the row's guard passes and its counter is below N,
//    the row fires and the counter goes up by one. When the counter is N, the row does not fire:
//    the machine runs the source's exit actions, the fallback's own actions (`then F / a, b`; not
//    the row's), and F's entry actions, records kRetryExhausted, and the counter returns to 0.
//    Rows that name one counter (`retry approach 3 then F`) share it: each firing of any of them
//    counts, each compares the shared count with its own N, and the counter resets when the
//    machine leaves the union of their source states (or a fallback is taken). A counter also
//    returns to 0 when any other row (or another row's fallback) takes the machine out of the retry
//    row's source set — from a state the row can fire from to a state it cannot fire from: the
//    recovery loop was left some other way. Internal rows and moves that stay inside the set
//    keep the count; a new engine starts at 0.
//
// Threading: Post() and PostByName() may be called from any thread; everything else on the
// engine's thread (the one that calls Start, Tick, Dispatch, Drain). state() may be read anywhere.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "dsl/behaviour_host.h"
#include "dsl/clock.h"
#include "dsl/interpreter_hooks.h"
#include "dsl/mission_model.h"
#include "dsl/trace.h"

namespace sortie::dsl {

// "" when `arguments` match the parameters of `event` (count, type and dimension, in order);
// otherwise a one-line reason such as "PositionYaw expects 4 arguments (x, y, z, yaw), got 3".
std::string CheckEventArguments(const MissionModel& model, int event,
                                std::span<const Value> arguments);

class Engine : public EngineHooks {
 public:
  // The model, host and clock must outlive the engine.
  Engine(const MissionModel& model, BehaviourHost& host, MissionClock& clock);
  virtual ~Engine() = default;
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // "interp" or "msm".
  virtual const char* kind() const = 0;

  // Adds a sink (not owned; must outlive the engine). Records reach sinks in order on the engine
  // thread. With no sink the engine skips building records altogether.
  void AddSink(TraceSink& sink);

  // Enters the initial state (its entry actions run), records the note "started"
  // (TraceRecord::kNote, `to` = the state), then drains the queue. Must be called once, before
  // Dispatch or Tick.
  void Start();

  // Thread-safe: queues an event by index (programming error if out of range). It is processed
  // by the next Drain/Dispatch/Tick on the engine thread, after every event queued before it.
  void Post(int event, std::vector<Value> arguments = {});

  // Thread-safe: queues an operator event by name after checking that the mission declares it and
  // that `arguments` match its parameters. Returns "" when queued; otherwise the reason, and a
  // kOperatorRefused record (with that reason) is emitted at the next drain. Never throws.
  std::string PostByName(std::string_view event, std::vector<Value> arguments = {});

  // Thread-safe: records a kOperatorRefused for an operator event refused before it could be
  // posted (e.g. an event script line whose arguments do not parse), at the next drain.
  void RefuseOperatorEvent(std::string_view event, std::string reason);

  // Engine thread: processes `event` now (after anything already queued), to completion. Called
  // from inside an action it queues instead (run to completion).
  void Dispatch(int event, EventArguments arguments = {});

  // Engine thread: processes every queued event, and the events they cause, to completion.
  void Drain();

  // Engine thread: one tick of mission time (see the semantics above).
  void Tick();

  int state() const { return state_.load(std::memory_order_relaxed); }
  const std::string& state_name() const;
  bool started() const { return started_; }
  bool finished() const { return finished_; }
  // Number of trace records emitted so far (the next record's sequence number).
  std::uint64_t sequence() const { return sequence_; }
  // The current counter of a retry row (0 for rows without retry).
  int retry_count(int transition) const;
  // Mission time at which the active state was entered.
  double entered_at() const { return entered_at_; }

  const MissionModel& model() const { return model_; }

  // ---- Hooks for the dispatchers (Interpreter, generated machines); not for mission code. ----
  // Evaluates guard call `call` of row `transition` through the host; the result is traced.
  bool EvaluateGuard(int transition, int call) final;
  // Called once per row tried, with its guard's result. True: the row fires (the caller then runs
  // ExitState/RunActions/EnterState as the row requires). False: the guard blocked it, or its
  // retries are spent — in that case TakeExhausted(transition) is true and the caller takes the
  // fallback (ExitState(source), EnterState(fallback)).
  bool TryRow(int transition, bool guard_passed) final;
  bool TakeExhausted(int transition) final;
  void ExitState(int state) final;
  void RunActions(int transition) final;
  void RunFallbackActions(int transition) final;
  void EnterState(int state) final;
  int TargetLeaf(int transition, bool fallback) final;

  // The leaf entered when `state` is entered as a target: itself for a leaf; for a composite, its
  // history (if declared and the composite was entered before) or its initial sub-state, down to
  // a leaf. Depends on what this engine has entered so far.
  int EntryLeaf(int state) const;

 protected:
  // Enters the initial state through EnterState.
  virtual void StartMachine() = 0;
  // Tries the rows of (state(), event) through the hooks above.
  virtual void DispatchEvent(int event) = 0;

 private:
  struct Posted {
    int event = -1;  // -1: a refused operator event (`refusal` says why)
    std::vector<Value> arguments;
    std::string name;
    std::string refusal;
  };

  void Process(int event, EventArguments arguments);
  void FinishEvent();
  void ResetRetriesLeaving(int from, int to, int moving_row);
  void QueueRaises(const std::vector<EventRaise>& raises);
  // The composite (or -1, the root) inside which the current row's exits and entries happen.
  int Scope() const;
  bool Contains(int ancestor, int state) const;
  TraceRecord& BeginRecord(TraceRecord::Kind kind, double time);
  void Emit();
  void EmitRejected(const std::string& reason);
  bool tracing() const { return !sinks_.empty(); }

  const MissionModel& model_;
  BehaviourHost& host_;
  MissionClock& clock_;
  std::vector<TraceSink*> sinks_;

  std::atomic<int> state_{-1};
  bool started_ = false;
  bool finished_ = false;
  bool processing_ = false;
  double entered_at_ = 0.0;
  std::vector<double> state_entered_at_;  // per state: mission time of its last entry
  std::vector<bool> timeout_raised_;      // per state: its timeout was raised since that entry
  std::vector<int> last_child_;  // per composite: the sub-state entered last (-1: never entered)
  std::vector<int> chain_;       // scratch: the active states, outermost first
  std::uint64_t sequence_ = 0;

  std::vector<int> counter_of_;                    // per transition: its retry counter (-1: none)
  std::vector<int> retry_count_;                   // per counter
  std::vector<std::vector<int>> retry_rows_from_;  // per state: counters of rows it can fire
  std::vector<std::vector<bool>> retry_source_;    // per counter: its rows' source states

  // The event being processed.
  int event_ = -1;
  EventArguments arguments_;
  double now_ = 0.0;
  int from_ = -1;
  int firing_row_ = -1;
  int exhausted_row_ = -1;
  int target_leaf_ = -1;  // the leaf the firing (or exhausted) row enters
  std::vector<GuardResult> guard_results_;
  std::size_t guard_count_ = 0;
  std::vector<int> blocked_rows_;
  std::vector<Value> internal_arguments_;
  TraceRecord record_;

  std::mutex inbox_mutex_;
  std::vector<Posted> inbox_;  // guarded by inbox_mutex_
  std::atomic<std::size_t> pending_{0};
  std::vector<Posted> batch_;  // engine thread only
};

// The table-driven engine: runs any checked mission at once.
class Interpreter final : public Engine {
 public:
  Interpreter(const MissionModel& model, BehaviourHost& host, MissionClock& clock)
      : Engine(model, host, clock) {}
  const char* kind() const override { return "interp"; }

 protected:
  void StartMachine() override;
  void DispatchEvent(int event) override;

 private:
  bool EvaluateNode(int transition, const Guard& guard, int node);
};

// The engine of a generated Boost.MSM machine (see dsl/msm_generator.h). `machine` must have been
// generated from a model with the same ModelFingerprint as `model` (app/ checks this).
class CompiledEngine final : public Engine {
 public:
  CompiledEngine(const CompiledMachine& machine, const MissionModel& model, BehaviourHost& host,
                 MissionClock& clock)
      : Engine(model, host, clock), dispatcher_(machine.make(*this)) {}
  const char* kind() const override { return "msm"; }

 protected:
  void StartMachine() override { dispatcher_->Start(); }
  void DispatchEvent(int event) override { dispatcher_->Dispatch(event); }

 private:
  std::unique_ptr<MsmDispatcher> dispatcher_;
};

}  // namespace sortie::dsl
