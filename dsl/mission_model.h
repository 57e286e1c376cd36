// MissionModel: the checked intermediate representation of a mission, the input of both engines
// (the interpreter and the generated Boost.MSM machine), the DOT exporter and the lints.
//
// Everything here is resolved: names are indices, parameters are in signature order with defaults
// filled in, quantities are normalised to SI (m, s, Hz, rad; percentages as fractions 0..1).
// The parser + checker (dsl/checker.h) are the only producers; everything else only reads it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sortie::dsl {

struct SourceLocation {
  std::string file;  // as given to the parser (imports: the imported file's path)
  int line = 0;      // 1-based; 0 = unknown / synthesised
  int column = 0;    // 1-based, in bytes
};

// The physical dimension of a quantity. Units in mission text map to one of these:
// m, cm, mm -> kLength; s, ms, min -> kTime; Hz -> kFrequency; % -> kRatio; rad, deg -> kAngle.
enum class Dimension { kNone, kLength, kTime, kFrequency, kRatio, kAngle, kSpeed, kAngularSpeed };

enum class ValueType { kNumber, kInteger, kBoolean, kString };

// A typed value. Numbers carry their dimension and are stored in SI (30 % is 0.30, 15 cm is 0.15).
// A list (`[(1 m, 2 m), (3 m, 4 m)]`) or tuple (`(1 m, 0 deg)`) has shape kList / kTuple and its
// elements in `items`; `type` is then unused (kNumber).
struct Value {
  enum class Shape { kScalar, kList, kTuple };
  ValueType type = ValueType::kNumber;
  Dimension dimension = Dimension::kNone;
  double number = 0.0;       // kNumber (and kInteger, converted, for convenience)
  std::int64_t integer = 0;  // kInteger
  bool boolean = false;      // kBoolean
  std::string text;          // kString
  Shape shape = Shape::kScalar;
  std::vector<Value> items{};  // kList, kTuple

  static Value Number(double v, Dimension d = Dimension::kNone) {
    Value x;
    x.type = ValueType::kNumber;
    x.dimension = d;
    x.number = v;
    return x;
  }
  static Value Integer(std::int64_t v) {
    Value x;
    x.type = ValueType::kInteger;
    x.integer = v;
    x.number = static_cast<double>(v);
    return x;
  }
  static Value Boolean(bool v) {
    Value x;
    x.type = ValueType::kBoolean;
    x.boolean = v;
    return x;
  }
  static Value List(std::vector<Value> v, Shape shape = Shape::kList) {
    Value x;
    x.shape = shape;
    x.items = std::move(v);
    return x;
  }
  static Value String(std::string v) {
    Value x;
    x.type = ValueType::kString;
    x.text = std::move(v);
    return x;
  }
  friend bool operator==(const Value&, const Value&) = default;
};

// "a length", "an angle", ... and "an integer", "a string", ...: for messages.
const char* DimensionPhrase(Dimension dimension);
const char* TypePhrase(ValueType type);

// A named, typed parameter of an event or a behaviour signature.
struct Parameter {
  std::string name;
  ValueType type = ValueType::kNumber;
  Dimension dimension = Dimension::kNone;
  std::optional<Value> default_value;  // behaviours only; events have no defaults
  std::vector<std::string> choices;    // a string parameter's allowed values (empty: any)
  // A list parameter (behaviours only): the argument is a list whose items are tuples with these
  // fields (a waypoint: x, y, z: m, yaw: rad), or, with no fields, scalars of type/dimension.
  bool list = false;
  std::vector<Parameter> fields{};
};

// A call of an action, guard or internal action, with its checked arguments.
struct BehaviourCall {
  std::string name;
  int behaviour = -1;            // index into the Vocabulary the model was checked against
  std::vector<Value> arguments;  // in signature order, defaults filled in
  SourceLocation location;
};

// A guard expression: `a && !b(x: 1 m) || c`. Stored as a tree of nodes in one vector; the root
// is the last node. Engines evaluate it with short-circuit, left to right.
struct GuardNode {
  enum class Kind { kCall, kNot, kAnd, kOr };
  Kind kind = Kind::kCall;
  int call = -1;              // kCall: index into Guard::calls
  int left = -1, right = -1;  // kNot uses left only
};
struct Guard {
  std::vector<BehaviourCall> calls;  // every guard behaviour in source order
  std::vector<GuardNode> nodes;      // root is nodes.back()
  std::string text;                  // the expression as written, for traces and graphs
};

// `raise Event` in a row's actions: the event is queued (run to completion: it is processed after
// the current event, its exit/transition/entry actions all done) with these arguments.
struct EventRaise {
  int event = -1;
  std::vector<Value> arguments{};  // in parameter order
  SourceLocation location{};
};

struct Event {
  std::string name;
  std::vector<Parameter> parameters;
  bool operator_event = false;  // raised by a user/operator (drawn green), not only by the machine
  SourceLocation location;
  bool abort_event = false;  // `abort event`: the event the airborne-safety lint follows
};

// `while CALL => Event`: polled once per tick while its state is active; the first internal
// action of a state that fires wins for that tick.
struct InternalAction {
  BehaviourCall call;
  int event = -1;
};

// `timeout 15 s => Abort`: raised once, `seconds` of mission time after entering the state.
struct Timeout {
  double seconds = 0.0;
  int event = -1;
  SourceLocation location;
};

// What reaching a `final` state means for a trial: `final state Delivered success`,
// `final state Aborted failure operator_abort "Operator aborted"`. kNone: the state declares none
// (a trial ending there is incomplete, not a success).
struct Outcome {
  enum class Kind { kNone, kSuccess, kFailure };
  Kind kind = Kind::kNone;
  std::string failure_mode;  // kFailure: the mode's identifier (snake_case), e.g. operator_abort
  std::string description;   // as written ("" if none)
  SourceLocation location;
};

struct State {
  std::string name;
  // Hierarchy: a composite state has children (its sub-states, in declaration order) and an
  // initial child; the active state of an engine is always a leaf (no children).
  int parent = -1;            // the enclosing composite, -1 at top level
  std::vector<int> children;  // sub-states (empty: a leaf)
  int initial_child = -1;     // composite: the sub-state entered when the composite is entered
  bool history = false;  // composite: shallow history (entered as a target, it resumes the child
                         // entered last; docs/engine.md "Shallow history")
  bool is_final = false;
  Outcome outcome;  // final states only
  std::vector<BehaviourCall> entry;
  std::vector<BehaviourCall> exit;
  std::vector<InternalAction> internal_actions;  // in file order
  std::optional<Timeout> timeout;
  std::vector<int> groups;  // groups this state belongs to
  SourceLocation location;
  bool is_safe = false;  // `safe state`: where the machine may rest under Abort (lint W005)
};

struct Group {
  std::string name;
  std::vector<int> states;
  SourceLocation location;
  bool airborne = false;  // `airborne group`: every member needs a path to a safe state (W005)
};

// `retry N then Fallback`: the row may fire N times; once its counter is spent, the event takes
// the machine to `fallback_state` instead (running the source's exit actions, then the
// fallback's entry actions). When a counter resets is part of the engine semantics (README).
struct Retry {
  int max_attempts = 0;
  int fallback_state = -1;  // the leaf entered (a composite fallback: its initial leaf, or
                            // the leaf its shallow history resumes at run time)
  SourceLocation location;
  int declared_fallback = -1;  // the state named after `then` (-1: fallback_state)
  int counter = -1;  // index into MissionModel::retry_counters (shared when named; -1: own)
  std::vector<BehaviourCall> actions{};  // `then F / actions`: run after exit, before F's entry
  std::vector<EventRaise> raises{};      // `raise` items of those actions (queued)
};

struct Transition {
  enum class SourceKind { kState, kGroup, kAny };
  SourceKind source_kind = SourceKind::kState;
  int source = -1;  // state index (kState) or group index (kGroup); unused for kAny
  int event = -1;
  int target = -1;  // state index; equal to the source state for internal rows
                    // (internal rows from a group or `any` source: -1, the active state stays);
                    // always a leaf: a composite target resolves to its initial leaf
                    // (with shallow history the engine may enter another: Engine::EntryLeaf)
  int declared_target = -1;  // the state named as target (may be a composite); -1 if internal
  bool internal = false;     // internal transition: actions only, no exit/entry, state unchanged
  std::optional<Guard> guard;
  std::vector<BehaviourCall> actions;
  std::vector<EventRaise> raises;  // `raise E` items of the actions, queued after them
  std::optional<Retry> retry;
  bool recovery = false;  // part of a fault-recovery loop (drawn red): has a retry, or marked
  SourceLocation location;
};

// `param NAME = VALUE`, with its effective value (after per-run overrides).
struct MissionParameter {
  std::string name;
  Value value;
  bool overridden = false;  // set from CheckOptions::overrides
  std::string text;         // the effective value as written (declaration or override)
  SourceLocation location;
};

// A retry counter: one per unnamed `retry N` row, one per name for `retry NAME N` rows.
struct RetryCounter {
  std::string name;       // "" for a row's own counter
  std::vector<int> rows;  // the rows that count on it
};

struct MissionModel {
  std::string name;
  std::string robot;      // the capability set the behaviours come from
  std::string world;      // default world file for sim runs ("" if none)
  double tick_hz = 50.0;  // internal actions run at this rate of mission time
  int initial_state = -1;
  std::vector<State> states;
  std::vector<Group> groups;
  std::vector<Event> events;
  std::vector<Transition> transitions;  // in file order (imports first, in import order)

  // `success when EXPR`: conditions over guards that observe the world, evaluated once when the
  // mission reaches a final state whose outcome is success; the trial succeeds only if all hold.
  std::vector<Guard> success_conditions;

  // The `operator` section: what the operator of an unattended trial does, as lines of the event
  // script syntax of dsl/event_script.h (`at 0.5 s Takeoff`, `once on enter Hovering
  // StartPicking`), checked against the mission by the checker. Not declared: an unattended trial
  // sends no operator event unless the run is given a script (`--events`).
  bool operator_declared = false;
  std::string operator_script;       // the section's lines, in event-script syntax
  SourceLocation operator_location;  // where the section starts

  std::vector<MissionParameter> parameters;  // in declaration order
  std::vector<RetryCounter> retry_counters;

  // dispatch[state][event]: the rows an engine tries, in order — rows whose source is the state
  // itself in file order, then group and `any` rows in file order. Filled by the checker.
  std::vector<std::vector<std::vector<int>>> dispatch;

  std::vector<std::string> source_files;  // the mission file and every import, for hashing
  std::string source_text;                // the mission file's text (hashed into campaigns)

  int FindState(const std::string& state_name) const;  // -1 if absent
  // True if `ancestor` is `state` or encloses it.
  bool Contains(int ancestor, int state) const;
  int FindEvent(const std::string& event_name) const;  // -1 if absent
};

}  // namespace sortie::dsl
