#include "dsl/interpreter.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "base/check.h"

namespace sortie::dsl {

namespace {

constexpr double kTimeSlack = 1e-9;  // s

[[noreturn]] void EngineCheckFailed(const char* message, long value) {
  ::sortie::CheckFailed(__FILE__, __LINE__, "engine invariant",
                        std::string(message) + " (" + std::to_string(value) + ")");
}

}  // namespace

std::string CheckEventArguments(const MissionModel& model, int event,
                                std::span<const Value> arguments) {
  const Event& declared = model.events[static_cast<std::size_t>(event)];
  const auto& parameters = declared.parameters;
  if (arguments.size() != parameters.size()) {
    std::string message = declared.name + " expects " + std::to_string(parameters.size()) +
                          (parameters.size() == 1 ? " argument" : " arguments");
    if (!parameters.empty()) {
      message += " (";
      for (std::size_t i = 0; i < parameters.size(); ++i) {
        message += (i ? ", " : "") + parameters[i].name;
      }
      message += ")";
    }
    return message + ", got " + std::to_string(arguments.size());
  }
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const Parameter& parameter = parameters[i];
    const Value& value = arguments[i];
    // An integer literal is accepted for a number parameter; nothing else converts.
    const bool type_ok = value.type == parameter.type || (parameter.type == ValueType::kNumber &&
                                                          value.type == ValueType::kInteger);
    if (!type_ok) {
      return declared.name + " argument '" + parameter.name + "' must be " +
             TypePhrase(parameter.type) + ", got " + TypePhrase(value.type);
    }
    if (parameter.type == ValueType::kNumber && value.dimension != parameter.dimension) {
      return declared.name + " argument '" + parameter.name + "' must be " +
             DimensionPhrase(parameter.dimension) + ", got " + DimensionPhrase(value.dimension);
    }
  }
  return "";
}

Engine::Engine(const MissionModel& model, BehaviourHost& host, MissionClock& clock)
    : model_(model),
      host_(host),
      clock_(clock),
      state_entered_at_(model.states.size(), 0.0),
      timeout_raised_(model.states.size(), false),
      last_child_(model.states.size(), -1),
      counter_of_(model.transitions.size(), -1),
      retry_count_(model.retry_counters.size() + model.transitions.size(), 0),
      retry_rows_from_(model.states.size()),
      retry_source_(model.retry_counters.size() + model.transitions.size()) {
  const std::size_t states = model.states.size();
  for (std::size_t r = 0; r < model.transitions.size(); ++r) {
    const Transition& t = model.transitions[r];
    if (!t.retry) continue;
    // A named (or checker-assigned) counter, else the row's own.
    const bool shared = t.retry->counter >= 0 &&
                        static_cast<std::size_t>(t.retry->counter) < model.retry_counters.size();
    const std::size_t counter =
        shared ? static_cast<std::size_t>(t.retry->counter) : model.retry_counters.size() + r;
    counter_of_[r] = static_cast<int>(counter);
    std::vector<bool>& source = retry_source_[counter];
    if (source.empty()) source.assign(states, false);
    for (std::size_t s = 0; s < states; ++s) {
      bool from = false;
      switch (t.source_kind) {
        case Transition::SourceKind::kState:
          from = Contains(t.source, static_cast<int>(s));
          break;
        case Transition::SourceKind::kGroup: {
          const auto& members = model.groups[static_cast<std::size_t>(t.source)].states;
          from = std::find(members.begin(), members.end(), static_cast<int>(s)) != members.end();
          break;
        }
        case Transition::SourceKind::kAny:
          from = true;
          break;
      }
      if (!from || source[s]) continue;
      source[s] = true;
      retry_rows_from_[s].push_back(static_cast<int>(counter));
    }
  }
  blocked_rows_.reserve(8);
  guard_results_.reserve(8);
}

bool Engine::Contains(int ancestor, int state) const {
  for (int s = state; s >= 0; s = model_.states[static_cast<std::size_t>(s)].parent) {
    if (s == ancestor) return true;
  }
  return false;
}

int Engine::Scope() const {
  const int row_index = firing_row_ >= 0 ? firing_row_ : exhausted_row_;
  if (row_index < 0) return -1;
  const Transition& row = model_.transitions[static_cast<std::size_t>(row_index)];
  const int source = row.source_kind == Transition::SourceKind::kState ? row.source : from_;
  int target = -1;
  if (firing_row_ >= 0) {
    target = row.declared_target >= 0 ? row.declared_target : row.target;
  } else {
    target = row.retry->declared_fallback >= 0 ? row.retry->declared_fallback
                                               : row.retry->fallback_state;
  }
  if (source < 0 || target < 0) return -1;
  for (int x = model_.states[static_cast<std::size_t>(source)].parent; x >= 0;
       x = model_.states[static_cast<std::size_t>(x)].parent) {
    if (x != target && Contains(x, target)) return x;
  }
  return -1;
}

void Engine::AddSink(TraceSink& sink) { sinks_.push_back(&sink); }

const std::string& Engine::state_name() const {
  static const std::string kNone;
  const int s = state();
  return s < 0 ? kNone : model_.states[static_cast<std::size_t>(s)].name;
}

int Engine::retry_count(int transition) const {
  const int counter = counter_of_.at(static_cast<std::size_t>(transition));
  return counter < 0 ? 0 : retry_count_[static_cast<std::size_t>(counter)];
}

void Engine::Start() {
  if (started_) EngineCheckFailed("Engine::Start called twice", 0);
  if (model_.initial_state < 0 ||
      static_cast<std::size_t>(model_.initial_state) >= model_.states.size()) {
    EngineCheckFailed("MissionModel has no valid initial state", model_.initial_state);
  }
  started_ = true;
  processing_ = true;
  now_ = clock_.Now();
  event_ = -1;
  arguments_ = {};
  StartMachine();
  if (tracing()) {
    TraceRecord& record = BeginRecord(TraceRecord::Kind::kNote, now_);
    record.event = "started";
    record.to = state_name();
    record.detail = "initial state " + state_name();
    Emit();
    if (finished_) {
      TraceRecord& final_record = BeginRecord(TraceRecord::Kind::kFinal, now_);
      final_record.to = state_name();
      Emit();
    }
  } else {
    sequence_ += finished_ ? 2 : 1;
  }
  processing_ = false;
  Drain();
}

void Engine::Post(int event, std::vector<Value> arguments) {
  if (event < 0 || static_cast<std::size_t>(event) >= model_.events.size()) {
    EngineCheckFailed("Engine::Post: event index out of range", event);
  }
  {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    inbox_.push_back(Posted{event, std::move(arguments), {}, {}});
    pending_.fetch_add(1, std::memory_order_release);
  }
}

std::string Engine::PostByName(std::string_view event, std::vector<Value> arguments) {
  std::string refusal;
  int index = -1;
  for (std::size_t e = 0; e < model_.events.size(); ++e) {
    if (model_.events[e].name == event) index = static_cast<int>(e);
  }
  if (index < 0) {
    refusal = "mission " + model_.name + " declares no event '" + std::string(event) + "'";
  } else {
    refusal = CheckEventArguments(model_, index, arguments);
  }
  {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    if (refusal.empty()) {
      inbox_.push_back(Posted{index, std::move(arguments), {}, {}});
    } else {
      inbox_.push_back(Posted{-1, std::move(arguments), std::string(event), refusal});
    }
    pending_.fetch_add(1, std::memory_order_release);
  }
  return refusal;
}

void Engine::RefuseOperatorEvent(std::string_view event, std::string reason) {
  std::lock_guard<std::mutex> lock(inbox_mutex_);
  inbox_.push_back(Posted{-1, {}, std::string(event), std::move(reason)});
  pending_.fetch_add(1, std::memory_order_release);
}

void Engine::Dispatch(int event, EventArguments arguments) {
  if (processing_) {
    Post(event, std::vector<Value>(arguments.begin(), arguments.end()));
    return;
  }
  if (!started_) EngineCheckFailed("Engine::Dispatch before Start", event);
  if (event < 0 || static_cast<std::size_t>(event) >= model_.events.size()) {
    EngineCheckFailed("Engine::Dispatch: event index out of range", event);
  }
  Drain();
  Process(event, arguments);
  Drain();
}

void Engine::Drain() {
  if (processing_ || !started_) return;
  while (pending_.load(std::memory_order_acquire) > 0) {
    {
      std::lock_guard<std::mutex> lock(inbox_mutex_);
      batch_.swap(inbox_);
      pending_.store(0, std::memory_order_relaxed);
    }
    for (Posted& posted : batch_) {
      if (posted.event >= 0) {
        Process(posted.event, posted.arguments);
      } else if (tracing()) {
        TraceRecord& record = BeginRecord(TraceRecord::Kind::kOperatorRefused, clock_.Now());
        record.from = state_name();
        record.event = posted.name;
        record.event_arguments = posted.arguments;
        record.reason = posted.refusal;
        Emit();
      } else {
        ++sequence_;
      }
    }
    batch_.clear();
  }
}

void Engine::Tick() {
  if (!started_) EngineCheckFailed("Engine::Tick before Start", 0);
  Drain();
  if (finished_) return;
  const double now = clock_.Now();
  const auto active_chain = [&] {
    chain_.clear();
    for (int s = state(); s >= 0; s = model_.states[static_cast<std::size_t>(s)].parent) {
      chain_.push_back(s);
    }
    std::reverse(chain_.begin(), chain_.end());  // outermost first
  };
  active_chain();
  const State& active = model_.states[static_cast<std::size_t>(state())];
  bool fired = false;
  for (std::size_t c = 0; c < chain_.size() && !fired; ++c) {
    const State& owner = model_.states[static_cast<std::size_t>(chain_[c])];
    for (const InternalAction& internal : owner.internal_actions) {
      internal_arguments_.clear();
      if (!host_.PollInternalAction(internal.call, now, internal_arguments_)) continue;
      if (tracing()) {
        TraceRecord& record = BeginRecord(TraceRecord::Kind::kInternalAction, now);
        record.from = active.name;
        record.event = model_.events[static_cast<std::size_t>(internal.event)].name;
        record.event_arguments.assign(internal_arguments_.begin(), internal_arguments_.end());
        record.detail = internal.call.name;
        Emit();
      } else {
        ++sequence_;
      }
      Process(internal.event, internal_arguments_);
      Drain();
      fired = true;
      break;
    }
  }
  if (finished_) return;
  active_chain();
  for (int s : chain_) {
    const State& owner = model_.states[static_cast<std::size_t>(s)];
    // A nanosecond of slack: entry and tick times are sums of tick periods in floating point,
    // and 16.04 - 1.04 may come out a hair below 15.
    if (!owner.timeout || timeout_raised_[static_cast<std::size_t>(s)] ||
        now - state_entered_at_[static_cast<std::size_t>(s)] + kTimeSlack <
            owner.timeout->seconds) {
      continue;
    }
    timeout_raised_[static_cast<std::size_t>(s)] = true;
    if (tracing()) {
      TraceRecord& record = BeginRecord(TraceRecord::Kind::kTimeout, now);
      record.from = state_name();
      record.event = model_.events[static_cast<std::size_t>(owner.timeout->event)].name;
      char text[48];
      std::snprintf(text, sizeof text, "timeout %g s", owner.timeout->seconds);
      record.detail = text;
      if (s != state()) record.detail += " of " + owner.name;
      Emit();
    } else {
      ++sequence_;
    }
    Process(owner.timeout->event, {});
    Drain();
    break;
  }
}

void Engine::Process(int event, EventArguments arguments) {
  processing_ = true;
  now_ = clock_.Now();
  event_ = event;
  arguments_ = arguments;
  from_ = state();
  firing_row_ = -1;
  exhausted_row_ = -1;
  target_leaf_ = -1;
  guard_count_ = 0;
  blocked_rows_.clear();
  if (finished_) {
    if (tracing())
      EmitRejected("run ended in final state " + state_name());
    else
      ++sequence_;
  } else if (std::string mismatch = CheckEventArguments(model_, event, arguments);
             !mismatch.empty()) {
    if (tracing())
      EmitRejected(mismatch);
    else
      ++sequence_;
  } else {
    DispatchEvent(event);
    FinishEvent();
  }
  processing_ = false;
}

bool Engine::EvaluateGuard(int transition, int call) {
  const BehaviourCall& behaviour = model_.transitions[static_cast<std::size_t>(transition)]
                                       .guard->calls[static_cast<std::size_t>(call)];
  const bool passed = host_.EvaluateGuard(behaviour, arguments_);
  if (tracing()) {
    if (guard_count_ < guard_results_.size()) {
      guard_results_[guard_count_].call = behaviour.name;
      guard_results_[guard_count_].passed = passed;
    } else {
      guard_results_.push_back(GuardResult{behaviour.name, passed});
    }
    ++guard_count_;
  }
  return passed;
}

bool Engine::TryRow(int transition, bool guard_passed) {
  if (!guard_passed) {
    blocked_rows_.push_back(transition);
    return false;
  }
  const Transition& row = model_.transitions[static_cast<std::size_t>(transition)];
  const int counter = counter_of_[static_cast<std::size_t>(transition)];
  if (row.retry && counter >= 0 &&
      retry_count_[static_cast<std::size_t>(counter)] >= row.retry->max_attempts) {
    exhausted_row_ = transition;
    target_leaf_ = EntryLeaf(row.retry->declared_fallback >= 0 ? row.retry->declared_fallback
                                                               : row.retry->fallback_state);
    return false;
  }
  firing_row_ = transition;
  target_leaf_ =
      row.internal ? -1 : EntryLeaf(row.declared_target >= 0 ? row.declared_target : row.target);
  return true;
}

int Engine::TargetLeaf(int transition, bool fallback) {
  return transition == (fallback ? exhausted_row_ : firing_row_) ? target_leaf_ : -1;
}

int Engine::EntryLeaf(int s) const {
  while (s >= 0) {
    const State& composite = model_.states[static_cast<std::size_t>(s)];
    if (composite.children.empty()) return s;
    const int last = last_child_[static_cast<std::size_t>(s)];
    s = composite.history && last >= 0 ? last : composite.initial_child;
  }
  return s;
}

bool Engine::TakeExhausted(int transition) { return exhausted_row_ == transition; }

void Engine::ExitState(int s) {
  const int scope = Scope();
  for (int x = s; x >= 0 && x != scope; x = model_.states[static_cast<std::size_t>(x)].parent) {
    for (const BehaviourCall& call : model_.states[static_cast<std::size_t>(x)].exit) {
      host_.RunAction(call, arguments_);
    }
  }
}

void Engine::QueueRaises(const std::vector<EventRaise>& raises) {
  for (const EventRaise& raise : raises) Post(raise.event, raise.arguments);
}

void Engine::RunActions(int transition) {
  const Transition& row = model_.transitions[static_cast<std::size_t>(transition)];
  for (const BehaviourCall& call : row.actions) host_.RunAction(call, arguments_);
  QueueRaises(row.raises);
}

void Engine::RunFallbackActions(int transition) {
  const Transition& row = model_.transitions[static_cast<std::size_t>(transition)];
  if (!row.retry) return;
  for (const BehaviourCall& call : row.retry->actions) host_.RunAction(call, arguments_);
  QueueRaises(row.retry->raises);
}

void Engine::EnterState(int s) {
  const int scope = Scope();
  std::size_t depth = 0;
  for (int x = s; x >= 0 && x != scope; x = model_.states[static_cast<std::size_t>(x)].parent) {
    ++depth;
  }
  state_.store(s, std::memory_order_relaxed);
  entered_at_ = now_;
  // Outermost first: walk down from the state just below the scope.
  for (std::size_t level = depth; level > 0; --level) {
    int x = s;
    for (std::size_t up = 1; up < level; ++up)
      x = model_.states[static_cast<std::size_t>(x)].parent;
    state_entered_at_[static_cast<std::size_t>(x)] = now_;
    timeout_raised_[static_cast<std::size_t>(x)] = false;
    const int parent = model_.states[static_cast<std::size_t>(x)].parent;
    if (parent >= 0) last_child_[static_cast<std::size_t>(parent)] = x;  // its shallow history
    for (const BehaviourCall& call : model_.states[static_cast<std::size_t>(x)].entry) {
      host_.RunAction(call, arguments_);
    }
  }
  if (model_.states[static_cast<std::size_t>(s)].is_final) finished_ = true;
}

void Engine::ResetRetriesLeaving(int from, int to, int moving_row) {
  const int moving = moving_row < 0 ? -1 : counter_of_[static_cast<std::size_t>(moving_row)];
  for (int c : retry_rows_from_[static_cast<std::size_t>(from)]) {
    if (c != moving && !retry_source_[static_cast<std::size_t>(c)][static_cast<std::size_t>(to)]) {
      retry_count_[static_cast<std::size_t>(c)] = 0;
    }
  }
}

void Engine::FinishEvent() {
  if (firing_row_ >= 0) {
    const Transition& row = model_.transitions[static_cast<std::size_t>(firing_row_)];
    const int counter_index = counter_of_[static_cast<std::size_t>(firing_row_)];
    int unused = 0;
    int& counter =
        counter_index < 0 ? unused : retry_count_[static_cast<std::size_t>(counter_index)];
    if (row.retry) ++counter;
    if (!row.internal) ResetRetriesLeaving(from_, state(), firing_row_);
    if (tracing()) {
      TraceRecord& record = BeginRecord(TraceRecord::Kind::kFired, now_);
      record.from = model_.states[static_cast<std::size_t>(from_)].name;
      record.event = model_.events[static_cast<std::size_t>(event_)].name;
      record.event_arguments.assign(arguments_.begin(), arguments_.end());
      record.to = state_name();
      record.transition = firing_row_;
      record.guards.assign(guard_results_.begin(),
                           guard_results_.begin() + static_cast<std::ptrdiff_t>(guard_count_));
      if (row.retry) {
        record.detail =
            "attempt " + std::to_string(counter) + " of " + std::to_string(row.retry->max_attempts);
      } else if (row.internal) {
        record.detail = "internal";
      }
      Emit();
    } else {
      ++sequence_;
    }
  } else if (exhausted_row_ >= 0) {
    const Transition& row = model_.transitions[static_cast<std::size_t>(exhausted_row_)];
    retry_count_[static_cast<std::size_t>(counter_of_[static_cast<std::size_t>(exhausted_row_)])] =
        0;
    ResetRetriesLeaving(from_, state(), exhausted_row_);
    if (tracing()) {
      TraceRecord& record = BeginRecord(TraceRecord::Kind::kRetryExhausted, now_);
      record.from = model_.states[static_cast<std::size_t>(from_)].name;
      record.event = model_.events[static_cast<std::size_t>(event_)].name;
      record.event_arguments.assign(arguments_.begin(), arguments_.end());
      record.to = state_name();
      record.transition = exhausted_row_;
      record.guards.assign(guard_results_.begin(),
                           guard_results_.begin() + static_cast<std::ptrdiff_t>(guard_count_));
      record.detail = std::to_string(row.retry->max_attempts) + " of " +
                      std::to_string(row.retry->max_attempts) + " attempts spent; fallback " +
                      state_name();
      Emit();
    } else {
      ++sequence_;
    }
  } else {
    if (tracing()) {
      const std::string& state = model_.states[static_cast<std::size_t>(from_)].name;
      const std::string& event = model_.events[static_cast<std::size_t>(event_)].name;
      if (blocked_rows_.empty()) {
        EmitRejected("no row for " + event + " in " + state);
      } else {
        std::string reason;
        for (std::size_t i = 0; i < blocked_rows_.size(); ++i) {
          const Transition& row = model_.transitions[static_cast<std::size_t>(blocked_rows_[i])];
          if (i > 0) reason += "; ";
          reason += "guard " + row.guard->text + " blocked";
        }
        EmitRejected(reason);
      }
    } else {
      ++sequence_;
    }
    return;
  }
  if (finished_) {
    if (tracing()) {
      TraceRecord& record = BeginRecord(TraceRecord::Kind::kFinal, now_);
      record.to = state_name();
      Emit();
    } else {
      ++sequence_;
    }
  }
}

void Engine::EmitRejected(const std::string& reason) {
  TraceRecord& record = BeginRecord(TraceRecord::Kind::kRejected, now_);
  record.from = model_.states[static_cast<std::size_t>(from_)].name;
  record.event = model_.events[static_cast<std::size_t>(event_)].name;
  record.event_arguments.assign(arguments_.begin(), arguments_.end());
  record.guards.assign(guard_results_.begin(),
                       guard_results_.begin() + static_cast<std::ptrdiff_t>(guard_count_));
  record.reason = reason;
  Emit();
}

TraceRecord& Engine::BeginRecord(TraceRecord::Kind kind, double time) {
  // One record object is reused so that strings and vectors keep their capacity between events.
  record_.kind = kind;
  record_.sequence = sequence_;
  record_.time = time;
  record_.from.clear();
  record_.event.clear();
  record_.event_arguments.clear();
  record_.to.clear();
  record_.transition = -1;
  record_.guards.clear();
  record_.reason.clear();
  record_.detail.clear();
  return record_;
}

void Engine::Emit() {
  ++sequence_;
  for (TraceSink* sink : sinks_) sink->Record(record_);
}

void Interpreter::StartMachine() { EnterState(model().initial_state); }

bool Interpreter::EvaluateNode(int transition, const Guard& guard, int node) {
  const GuardNode& n = guard.nodes[static_cast<std::size_t>(node)];
  switch (n.kind) {
    case GuardNode::Kind::kCall:
      return EvaluateGuard(transition, n.call);
    case GuardNode::Kind::kNot:
      return !EvaluateNode(transition, guard, n.left);
    case GuardNode::Kind::kAnd:
      return EvaluateNode(transition, guard, n.left) && EvaluateNode(transition, guard, n.right);
    case GuardNode::Kind::kOr:
      return EvaluateNode(transition, guard, n.left) || EvaluateNode(transition, guard, n.right);
  }
  return false;
}

void Interpreter::DispatchEvent(int event) {
  const int source = state();
  const MissionModel& m = model();
  const auto& rows = m.dispatch[static_cast<std::size_t>(source)][static_cast<std::size_t>(event)];
  for (int r : rows) {
    const Transition& row = m.transitions[static_cast<std::size_t>(r)];
    const bool passed = !row.guard || row.guard->nodes.empty() ||
                        EvaluateNode(r, *row.guard, static_cast<int>(row.guard->nodes.size()) - 1);
    if (!TryRow(r, passed)) {
      if (TakeExhausted(r)) {
        ExitState(source);
        RunFallbackActions(r);
        EnterState(TargetLeaf(r, /*fallback=*/true));
        return;
      }
      continue;
    }
    if (row.internal) {
      RunActions(r);
    } else {
      ExitState(source);
      RunActions(r);
      EnterState(TargetLeaf(r, /*fallback=*/false));
    }
    return;
  }
}

}  // namespace sortie::dsl
