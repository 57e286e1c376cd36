// The typed syntax tree of one mission file, as written (names unresolved, units unconverted),
// with the exact position of every piece. The parser produces it; the checker resolves it into a
// MissionModel.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sortie::dsl::ast {

// A span in the file the tree came from: 1-based line and column (bytes), length in bytes.
struct Position {
  int line = 0;
  int column = 0;
  int length = 1;
};

struct Name {
  std::string text;
  Position position;
};

// `0.8 m`, `30 %`, `-1.57 rad`, `2 m/s`, `3`, `true`, `"text"`.
struct Literal {
  enum class Kind { kNumber, kString, kBoolean };
  Kind kind = Kind::kNumber;
  double number = 0.0;       // kNumber, as written (not yet scaled by the unit)
  bool is_integer = false;   // kNumber written without '.' or exponent
  std::int64_t integer = 0;  // when is_integer
  bool boolean = false;      // kBoolean
  std::string text;          // kString, unescaped
  std::string unit;          // "" or m, cm, mm, s, ms, min, Hz, %, rad, deg, m/s, ...
  std::string param;         // a parameter reference (`approach_height`): the value is the param's
  Position position;         // the whole literal including its unit
  Position unit_position;
};

// `name: value` or a positional `value`.
struct Argument {
  std::optional<Name> name;
  Literal value;
};

// `behaviour` or `behaviour(arg, name: value, ...)`.
struct Call {
  Name name;
  std::vector<Argument> arguments;
  Position position;  // the whole call
};

// A guard expression in post-order: children before parents, root last (as GuardNode).
struct GuardNode {
  enum class Kind { kCall, kNot, kAnd, kOr };
  Kind kind = Kind::kCall;
  int call = -1;  // kCall: index into Guard::calls
  int left = -1, right = -1;
};
struct Guard {
  std::vector<Call> calls;
  std::vector<GuardNode> nodes;
  std::string text;  // as written between the brackets, whitespace-normalised
  Position position;
};

struct EventParameter {
  Name name;
  Name type;  // a unit (m, s, %, m/s, ...) or int, bool, string, number
};

// `[operator] [abort] event Name(param: type, ...)`.
struct EventDecl {
  Name name;
  std::vector<EventParameter> parameters;
  bool operator_event = false;
  bool abort_event = false;
  Position position;
};

// `[airborne] group name = State, State, ...`.
struct GroupDecl {
  Name name;
  std::vector<Name> members;
  bool airborne = false;
  Position position;
};

// `while call => Event`.
struct InternalAction {
  Call call;
  Name event;
  Position position;
};

// `timeout 15 s => Event`.
struct Timeout {
  Literal duration;
  Name event;
  Position position;
};

// `success` or `failure MODE ["description"]` after a final state's name.
struct OutcomeDecl {
  Name kind;  // "success" or "failure"
  std::optional<Name> failure_mode;
  std::optional<Literal> description;  // a string literal
  Position position;
};

// `[final] [safe] state Name [outcome] { entry ...  exit ...  while ...  timeout ... }`, or
// `extend state Name { ... }` adding to a state declared in an import. A body may hold nested
// state declarations (a composite state) and `initial Sub` / `history`.
struct StateDecl {
  Name name;
  std::optional<OutcomeDecl> outcome;
  std::optional<Name> initial;  // composite: the initial sub-state
  bool history = false;         // composite: `history` (shallow) was written
  Position history_position;
  int parent = -1;  // index (in MissionFile::states) of the enclosing composite, -1 at top level
  bool is_final = false;
  bool is_safe = false;
  bool is_extension = false;
  std::vector<Call> entry;
  std::vector<Call> exit;
  std::vector<InternalAction> internal_actions;
  std::vector<Timeout> timeouts;  // more than one is an error the checker reports
  Position position;
};

// `retry [counter] N then Fallback [/ actions]`.
struct Retry {
  std::optional<Name> counter;  // a named counter shared by every row that names it
  Literal count;
  Name fallback;
  std::vector<Call> actions;  // run on the way to the fallback (after exit, before entry)
  std::vector<Call> raises;   // `raise Event` items of those actions
  Position position;
};

// `[recovery] Source --Event--> Target [guard] / actions retry N then Fallback`
// with Source = Name | `any` | `any group`, Target = Name | `internal`.
struct Transition {
  enum class SourceKind { kState, kGroup, kAny };
  SourceKind source_kind = SourceKind::kState;
  Name source;  // state or group name; for kAny the `any` keyword
  Name event;
  Name target;  // for internal rows the `internal` keyword
  bool internal = false;
  bool marked_recovery = false;
  std::optional<Guard> guard;
  std::vector<Call> actions;
  std::vector<Call> raises;  // `raise Event` / `raise Event(args)` items of the action list
  std::optional<Retry> retry;
  Position position;  // the source
};

// `success when GUARD`.
struct SuccessCondition {
  Guard guard;
  Position position;  // the `success` keyword
};

// One line of an `operator { ... }` section: event-script text (dsl/event_script.h).
struct OperatorLine {
  std::string text;
  Position position;  // the line's first token
};
struct OperatorSection {
  std::vector<OperatorLine> lines;
  Position position;  // the `operator` keyword
};

// `param NAME = VALUE` where VALUE is a literal or a list `[v, v, ...]` whose items are literals
// or tuples `(v, v, ...)`.
struct ParamValue {
  enum class Kind { kLiteral, kList, kTuple };
  Kind kind = Kind::kLiteral;
  Literal literal;                // kLiteral
  std::vector<ParamValue> items;  // kList, kTuple
  Position position;
};
struct ParamDecl {
  Name name;
  ParamValue value;
  Position position;
};

// A file-level setting: `mission x`, `robot x`, `initial x`, `world "x"`, `tick 50 Hz`.
struct Setting {
  Name keyword;
  std::optional<Name> name;
  std::optional<Literal> value;
};

struct Import {
  std::string path;
  Position position;  // of the string
};

struct MissionFile {
  std::string file;
  std::optional<Setting> mission, robot, world, tick, initial;
  std::vector<Import> imports;
  std::vector<EventDecl> events;
  std::vector<GroupDecl> groups;
  std::vector<StateDecl> states;  // declarations and extensions, in file order
  std::vector<Transition> transitions;
  std::vector<SuccessCondition> success_conditions;
  std::vector<OperatorSection> operator_sections;  // more than one is an error (E030)
  std::vector<ParamDecl> params;
};

}  // namespace sortie::dsl::ast
