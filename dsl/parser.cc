#include "dsl/parser.h"

#include <array>
#include <charconv>
#include <numbers>

#include "dsl/lexer.h"

namespace sortie::dsl {

const UnitInfo* FindUnit(std::string_view name) {
  static constexpr double kDegree = std::numbers::pi / 180.0;
  static const std::array<UnitInfo, 15> kUnits = {{
      {"m", Dimension::kLength, 1.0},
      {"cm", Dimension::kLength, 0.01},
      {"mm", Dimension::kLength, 0.001},
      {"s", Dimension::kTime, 1.0},
      {"ms", Dimension::kTime, 0.001},
      {"min", Dimension::kTime, 60.0},
      {"Hz", Dimension::kFrequency, 1.0},
      {"%", Dimension::kRatio, 0.01},
      {"rad", Dimension::kAngle, 1.0},
      {"deg", Dimension::kAngle, kDegree},
      {"m/s", Dimension::kSpeed, 1.0},
      {"cm/s", Dimension::kSpeed, 0.01},
      {"mm/s", Dimension::kSpeed, 0.001},
      {"rad/s", Dimension::kAngularSpeed, 1.0},
      {"deg/s", Dimension::kAngularSpeed, kDegree},
  }};
  for (const UnitInfo& unit : kUnits) {
    if (name == unit.name) return &unit;
  }
  return nullptr;
}

namespace {

struct SyntaxError {};

class Parser {
 public:
  Parser(std::string_view source, const std::string& file, Diagnostics& diagnostics)
      : source_(source), file_(file), diagnostics_(diagnostics) {
    tokens_ = Lex(source, file, diagnostics);
    result_.file = file;
  }

  ast::MissionFile Run() {
    while (!At(TokenKind::kEnd) && !diagnostics_.saturated()) {
      try {
        ParseDeclaration();
      } catch (const SyntaxError&) {
        SynchronizeTopLevel();
      }
    }
    return std::move(result_);
  }

 private:
  // ---- token access -------------------------------------------------------------------------
  const Token& Peek(std::size_t ahead = 0) const {
    const std::size_t index = position_ + ahead;
    return index < tokens_.size() ? tokens_[index] : tokens_.back();
  }
  bool At(TokenKind kind) const { return Peek().kind == kind; }
  bool AtWord(std::string_view word) const {
    return Peek().kind == TokenKind::kIdentifier && Peek().text == word;
  }
  const Token& Advance() {
    const Token& token = Peek();
    if (position_ + 1 < tokens_.size()) ++position_;
    return token;
  }
  ast::Position PositionOf(const Token& token) const {
    return {token.line, token.column, static_cast<int>(token.text.empty() ? 1 : token.text.size())};
  }
  // The span from `first` to the end of the previous token (same line only; else first's).
  ast::Position SpanFrom(const Token& first) const {
    ast::Position position = PositionOf(first);
    if (position_ == 0) return position;
    const Token& last = tokens_[position_ - 1];
    if (last.line == first.line && last.column >= first.column) {
      position.length = last.column + static_cast<int>(last.text.size()) - first.column;
    }
    return position;
  }

  std::string Describe(const Token& token) const {
    if (token.kind == TokenKind::kEnd) return "end of file";
    return "'" + std::string(token.text) + "'";
  }

  [[noreturn]] void Fail(const Token& token, const std::string& message, std::string hint = "") {
    diagnostics_.Error("E003", {file_, token.line, token.column}, PositionOf(token).length, message,
                       std::move(hint), source_);
    throw SyntaxError{};
  }
  [[noreturn]] void Expected(const std::string& what, std::string hint = "") {
    Fail(Peek(), "expected " + what + ", found " + Describe(Peek()), std::move(hint));
  }
  const Token& Expect(TokenKind kind, const std::string& what = "", std::string hint = "") {
    if (!At(kind)) Expected(what.empty() ? TokenKindName(kind) : what, std::move(hint));
    return Advance();
  }
  ast::Name ExpectName(const std::string& what) {
    if (!At(TokenKind::kIdentifier)) Expected(what);
    const Token& token = Advance();
    return {std::string(token.text), PositionOf(token)};
  }
  void ExpectWord(std::string_view word, std::string hint = "") {
    if (!AtWord(word)) Expected("'" + std::string(word) + "'", std::move(hint));
    Advance();
  }

  // Skips to the next token that starts a line outside any `{ }` body.
  void SynchronizeTopLevel() {
    int depth = 0;
    bool first = true;
    while (!At(TokenKind::kEnd)) {
      const Token& token = Peek();
      if (!first && token.first_on_line && depth == 0 && token.kind != TokenKind::kRightBrace) {
        return;
      }
      first = false;
      if (token.kind == TokenKind::kLeftBrace) ++depth;
      if (token.kind == TokenKind::kRightBrace && depth > 0) --depth;
      Advance();
    }
  }
  // Inside a state body: skips to the next line start or the closing brace.
  void SynchronizeInBody() {
    bool first = true;
    while (!At(TokenKind::kEnd) && !At(TokenKind::kRightBrace)) {
      if (!first && Peek().first_on_line) return;
      first = false;
      Advance();
    }
  }

  // ---- declarations --------------------------------------------------------------------------
  void ParseDeclaration() {
    const Token& token = Peek();
    if (token.kind != TokenKind::kIdentifier) {
      std::string hint =
          token.kind == TokenKind::kRightBrace ? "this '}' closes no state body" : "";
      if (token.kind == TokenKind::kSlash && Peek(1).kind == TokenKind::kSlash) {
        hint = "comments start with '#', not '//'";
      }
      Expected("a declaration (mission, event, group, state, import, ...) or a transition", hint);
    }
    if (Peek(1).kind == TokenKind::kArrowTail && token.text != "recovery") {
      ParseTransition(false);
      return;
    }
    const std::string_view word = token.text;
    if (word == "mission" || word == "robot" || word == "initial") {
      ParseNameSetting(word);
    } else if (word == "world") {
      ParseWorld();
    } else if (word == "tick") {
      ParseTick();
    } else if (word == "import") {
      Advance();
      const Token& path =
          Expect(TokenKind::kString, "a quoted file name", "write `import \"uav_basic.mission\"`");
      result_.imports.push_back({Unquote(path.text), PositionOf(path)});
    } else if (word == "any") {
      ParseTransition(false);
    } else if (word == "operator" && Peek(1).kind == TokenKind::kLeftBrace) {
      ParseOperatorSection();
    } else if (word == "success" && Peek(1).kind == TokenKind::kIdentifier &&
               Peek(1).text == "when") {
      const Token& keyword = Advance();
      Advance();
      ast::SuccessCondition condition;
      condition.position = PositionOf(keyword);
      condition.guard = ParseGuard();
      result_.success_conditions.push_back(std::move(condition));
      if (!Peek().first_on_line && !At(TokenKind::kEnd)) {
        Expected("the end of the success condition", "write `success when guard && guard`");
      }
    } else if (word == "param") {
      ParseParam();
    } else if (word == "recovery") {
      const Token& keyword = Advance();
      ParseTransition(true, &keyword);
    } else if (word == "extend") {
      const Token& first = Advance();
      ExpectWord("state", "only states can be extended: `extend state Name { ... }`");
      ParseState(first, false, false, true);
    } else if (word == "event" || word == "operator" || word == "abort" || word == "group" ||
               word == "airborne" || word == "state" || word == "final" || word == "safe") {
      ParseModifiedDeclaration();
    } else {
      Advance();
      if (At(TokenKind::kArrowHead) || At(TokenKind::kFatArrow)) {
        Fail(Peek(), "expected '--' before the event name",
             "a transition is written `Source --Event--> Target`");
      }
      Fail(token, "expected a declaration or a transition, found '" + std::string(word) + "'",
           "a transition is written `Source --Event--> Target`; declarations start with mission, "
           "robot, world, tick, initial, import, param, event, group, state, extend, operator or "
           "success");
    }
  }

  void SetOnce(std::optional<ast::Setting>& slot, ast::Setting setting) {
    if (slot) {
      diagnostics_.Error(
          "E030", {file_, setting.keyword.position.line, setting.keyword.position.column},
          setting.keyword.position.length, "'" + setting.keyword.text + "' is set twice",
          "first set at line " + std::to_string(slot->keyword.position.line), source_);
      return;
    }
    slot = std::move(setting);
  }

  void ParseNameSetting(std::string_view word) {
    const Token& keyword = Advance();
    ast::Setting setting;
    setting.keyword = {std::string(word), PositionOf(keyword)};
    setting.name = ExpectName(word == "initial" ? "the initial state's name" : "a name");
    if (word == "mission") SetOnce(result_.mission, std::move(setting));
    if (word == "robot") SetOnce(result_.robot, std::move(setting));
    if (word == "initial") SetOnce(result_.initial, std::move(setting));
  }

  void ParseWorld() {
    const Token& keyword = Advance();
    ast::Setting setting;
    setting.keyword = {"world", PositionOf(keyword)};
    const Token& path = Expect(TokenKind::kString, "a quoted world file name");
    ast::Literal literal;
    literal.kind = ast::Literal::Kind::kString;
    literal.text = Unquote(path.text);
    literal.position = PositionOf(path);
    setting.value = literal;
    SetOnce(result_.world, std::move(setting));
  }

  void ParseTick() {
    const Token& keyword = Advance();
    ast::Setting setting;
    setting.keyword = {"tick", PositionOf(keyword)};
    setting.value = ParseQuantity("the tick rate, e.g. `tick 50 Hz`");
    SetOnce(result_.tick, std::move(setting));
  }

  void ParseModifiedDeclaration() {
    const Token& first = Peek();
    bool operator_event = false, abort_event = false, airborne = false, is_final = false,
         is_safe = false;
    while (true) {
      if (AtWord("operator")) {
        operator_event = true;
      } else if (AtWord("abort")) {
        abort_event = true;
      } else if (AtWord("airborne")) {
        airborne = true;
      } else if (AtWord("final")) {
        is_final = true;
      } else if (AtWord("safe")) {
        is_safe = true;
      } else {
        break;
      }
      Advance();
    }
    if (AtWord("event")) {
      if (airborne || is_final || is_safe) {
        Fail(first, "'" + std::string(first.text) + "' does not apply to an event",
             "events take `operator` and `abort`");
      }
      Advance();
      ParseEvent(first, operator_event, abort_event);
    } else if (AtWord("group")) {
      if (operator_event || abort_event || is_final || is_safe) {
        Fail(first, "'" + std::string(first.text) + "' does not apply to a group",
             "groups take `airborne`");
      }
      Advance();
      ParseGroup(first, airborne);
    } else if (AtWord("state")) {
      if (operator_event || abort_event || airborne) {
        Fail(first, "'" + std::string(first.text) + "' does not apply to a state",
             "states take `final` and `safe`");
      }
      Advance();
      ParseState(first, is_final, is_safe, false);
    } else {
      Expected("'event', 'group' or 'state'");
    }
  }

  void ParseEvent(const Token& first, bool operator_event, bool abort_event) {
    ast::EventDecl event;
    event.name = ExpectName("the event's name");
    event.operator_event = operator_event;
    event.abort_event = abort_event;
    event.position = PositionOf(first);
    if (At(TokenKind::kLeftParen)) {
      Advance();
      if (!At(TokenKind::kRightParen)) {
        while (true) {
          ast::EventParameter parameter;
          parameter.name = ExpectName("a parameter name");
          Expect(TokenKind::kColon, "':' and the parameter's type",
                 "write `name: unit` (m, s, rad, %, ...) or `name: int|bool|string|number`");
          parameter.type = ParseTypeName();
          event.parameters.push_back(std::move(parameter));
          if (!At(TokenKind::kComma)) break;
          Advance();
        }
      }
      Expect(TokenKind::kRightParen, "',' or ')'");
    }
    result_.events.push_back(std::move(event));
  }

  ast::Name ParseTypeName() {
    const Token& first = Peek();
    std::string text;
    if (At(TokenKind::kPercent)) {
      Advance();
      return {"%", PositionOf(first)};
    }
    if (!At(TokenKind::kIdentifier)) Expected("a type (a unit, int, bool, string or number)");
    text = std::string(Advance().text);
    if (At(TokenKind::kSlash) && !Peek().space_before && Peek(1).kind == TokenKind::kIdentifier &&
        !Peek(1).space_before) {
      Advance();
      text += "/" + std::string(Advance().text);
    }
    return {text, SpanFrom(first)};
  }

  void ParseGroup(const Token& first, bool airborne) {
    ast::GroupDecl group;
    group.airborne = airborne;
    group.position = PositionOf(first);
    group.name = ExpectName("the group's name");
    Expect(TokenKind::kEquals, "'=' and the group's states");
    while (true) {
      group.members.push_back(ExpectName("a state name"));
      if (!At(TokenKind::kComma)) break;
      Advance();
    }
    result_.groups.push_back(std::move(group));
  }

  void ParseState(const Token& first, bool is_final, bool is_safe, bool is_extension,
                  int parent = -1) {
    const std::size_t index = result_.states.size();
    result_.states.emplace_back();
    {
      ast::StateDecl& state = result_.states[index];
      state.is_final = is_final;
      state.is_safe = is_safe;
      state.is_extension = is_extension;
      state.parent = parent;
      state.position = PositionOf(first);
    }
    ast::Name name = ExpectName("the state's name");
    if (name.text == "any" || name.text == "internal") {
      diagnostics_.Error("E003", {file_, name.position.line, name.position.column},
                         name.position.length,
                         "'" + name.text + "' is reserved and cannot name a state",
                         "choose another name", source_);
    }
    result_.states[index].name = std::move(name);
    if ((AtWord("success") || AtWord("failure")) && !Peek().first_on_line) {
      const Token& kind = Advance();
      ast::OutcomeDecl outcome;
      outcome.kind = {std::string(kind.text), PositionOf(kind)};
      outcome.position = PositionOf(kind);
      if (kind.text == "failure") {
        outcome.failure_mode =
            ExpectName("the failure mode (an identifier such as operator_abort)");
        if (At(TokenKind::kString) && !Peek().first_on_line) {
          const Token& text = Advance();
          ast::Literal description;
          description.kind = ast::Literal::Kind::kString;
          description.text = Unquote(text.text);
          description.position = PositionOf(text);
          outcome.description = std::move(description);
        }
      }
      result_.states[index].outcome = std::move(outcome);
    } else if (At(TokenKind::kIdentifier) && !Peek().first_on_line) {
      Expected("'{', `success` or `failure MODE \"description\"`",
               "a final state declares its outcome: `final state Delivered success`");
    }
    if (At(TokenKind::kLeftBrace)) {
      const Token& open = Advance();
      while (!At(TokenKind::kRightBrace)) {
        if (At(TokenKind::kEnd)) {
          diagnostics_.Error("E003", {file_, open.line, open.column}, 1,
                             "state body '{' is never closed", "add '}' after the last item",
                             source_);
          break;
        }
        try {
          ParseStateItem(index);
        } catch (const SyntaxError&) {
          SynchronizeInBody();
        }
        if (diagnostics_.saturated()) break;
      }
      if (At(TokenKind::kRightBrace)) Advance();
    } else if (is_extension) {
      Expected("'{' and the items to add");
    }
  }

  void ParseStateItem(std::size_t index) {
    const Token& first = Peek();
    if (AtWord("state") || AtWord("final") || AtWord("safe")) {
      bool is_final = false, is_safe = false;
      while (AtWord("final") || AtWord("safe")) {
        (Peek().text == "final" ? is_final : is_safe) = true;
        Advance();
      }
      ExpectWord("state", "a composite state's body may hold `state Sub { ... }`");
      ParseState(first, is_final, is_safe, false, static_cast<int>(index));
      return;
    }
    ast::StateDecl& state = result_.states[index];
    if (AtWord("initial")) {
      Advance();
      if (state.initial) {
        diagnostics_.Error("E030", {file_, first.line, first.column}, 7,
                           "state '" + state.name.text + "' has a second initial sub-state", "",
                           source_);
      }
      state.initial = ExpectName("the initial sub-state's name");
      return;
    }
    if (AtWord("history")) {
      Advance();
      if (state.history) {
        diagnostics_.Error("E030", {file_, first.line, first.column}, 7,
                           "state '" + state.name.text + "' says `history` twice", "", source_);
      }
      state.history = true;
      state.history_position = PositionOf(first);
      return;
    }
    if (AtWord("entry") || AtWord("exit")) {
      const bool entry = first.text == "entry";
      Advance();
      std::vector<ast::Call> calls = ParseCallList("an action");
      auto& list = entry ? state.entry : state.exit;
      for (auto& call : calls) list.push_back(std::move(call));
    } else if (AtWord("while")) {
      Advance();
      ast::InternalAction action;
      action.call = ParseCall("an internal action");
      Expect(TokenKind::kFatArrow, "'=>' and the event it raises",
             "write `while condition(args) => Event`");
      action.event = ExpectName("the event to raise");
      action.position = SpanFrom(first);
      state.internal_actions.push_back(std::move(action));
    } else if (AtWord("timeout")) {
      Advance();
      ast::Timeout timeout;
      if (At(TokenKind::kIdentifier) && Peek(1).kind == TokenKind::kFatArrow) {
        timeout.duration.position = PositionOf(Peek());
        timeout.duration.param = std::string(Advance().text);
      } else {
        timeout.duration = ParseQuantity("a duration, e.g. `timeout 15 s => Abort`");
      }
      Expect(TokenKind::kFatArrow, "'=>' and the event it raises", "write `timeout 15 s => Event`");
      timeout.event = ExpectName("the event to raise");
      timeout.position = SpanFrom(first);
      state.timeouts.push_back(std::move(timeout));
    } else if (first.kind == TokenKind::kIdentifier && Peek(1).kind == TokenKind::kArrowTail) {
      Fail(first, "transitions are written outside state bodies",
           "close the state with '}' before its transitions");
    } else {
      Expected("'entry', 'exit', 'while', 'timeout', 'initial', 'history', 'state' or '}'");
    }
  }

  // `operator { LINE ... }`: each line is event-script text, checked by the checker.
  void ParseOperatorSection() {
    const Token& keyword = Advance();
    ast::OperatorSection section;
    section.position = PositionOf(keyword);
    const Token& open = Advance();  // '{'
    while (!At(TokenKind::kRightBrace)) {
      if (At(TokenKind::kEnd)) {
        diagnostics_.Error("E003", {file_, open.line, open.column}, 1,
                           "operator section '{' is never closed", "add '}' after the last line",
                           source_);
        break;
      }
      const Token& line_first = Advance();
      const Token* line_last = &line_first;
      while (!At(TokenKind::kEnd) && !At(TokenKind::kRightBrace) && !Peek().first_on_line) {
        line_last = &Advance();
      }
      const char* begin = line_first.text.data();
      const char* end = line_last->text.data() + line_last->text.size();
      ast::OperatorLine line;
      line.text = std::string(begin, static_cast<std::size_t>(end - begin));
      line.position = PositionOf(line_first);
      line.position.length = static_cast<int>(end - begin);
      section.lines.push_back(std::move(line));
    }
    if (At(TokenKind::kRightBrace)) Advance();
    result_.operator_sections.push_back(std::move(section));
  }

  // `param NAME = VALUE`.
  void ParseParam() {
    const Token& keyword = Advance();
    ast::ParamDecl param;
    param.position = PositionOf(keyword);
    param.name = ExpectName("the parameter's name");
    Expect(TokenKind::kEquals, "'=' and the parameter's value",
           "write `param approach_height = 2.1 m`");
    param.value = ParseParamValue(0);
    if (!Peek().first_on_line && !At(TokenKind::kEnd)) Expected("the end of the parameter");
    result_.params.push_back(std::move(param));
  }

  ast::ParamValue ParseParamValue(int depth) {
    ast::ParamValue value;
    const Token& first = Peek();
    value.position = PositionOf(first);
    if (At(TokenKind::kLeftBracket) && depth == 0) {
      Advance();
      value.kind = ast::ParamValue::Kind::kList;
      if (!At(TokenKind::kRightBracket)) {
        while (true) {
          value.items.push_back(ParseParamValue(depth + 1));
          if (value.items.size() > 100000) Fail(Peek(), "list too long (more than 100000 items)");
          if (!At(TokenKind::kComma)) break;
          Advance();
        }
      }
      Expect(TokenKind::kRightBracket, "',' or ']'");
    } else if (At(TokenKind::kLeftParen) && depth <= 1) {
      Advance();
      value.kind = ast::ParamValue::Kind::kTuple;
      while (true) {
        value.items.push_back(ParseParamValue(2));
        if (value.items.size() > 64) Fail(Peek(), "tuple too long (more than 64 values)");
        if (!At(TokenKind::kComma)) break;
        Advance();
      }
      Expect(TokenKind::kRightParen, "',' or ')'");
    } else {
      value.literal = ParseLiteral();
      if (!value.literal.param.empty()) {
        Fail(first, "a parameter's value is a literal, not another parameter",
             "write the value itself");
      }
    }
    value.position = SpanFrom(first);
    return value;
  }

  // `start` is the `recovery` keyword when there is one: the row's position starts there.
  void ParseTransition(bool marked_recovery, const Token* start = nullptr) {
    ast::Transition row;
    row.marked_recovery = marked_recovery;
    const Token& first = Peek();
    row.position = PositionOf(start != nullptr ? *start : first);
    if (AtWord("any")) {
      Advance();
      row.source = {"any", PositionOf(first)};
      row.source_kind = ast::Transition::SourceKind::kAny;
      if (At(TokenKind::kIdentifier)) {
        row.source = ExpectName("a group name");
        row.source_kind = ast::Transition::SourceKind::kGroup;
      }
    } else {
      row.source = ExpectName("the source state");
    }
    Expect(TokenKind::kArrowTail, "'--' and the event", "write `Source --Event--> Target`");
    row.event = ExpectName("the event's name");
    Expect(TokenKind::kArrowHead, "'-->' after the event", "write `Source --Event--> Target`");
    row.target = ExpectName("the target state (or `internal`)");
    row.internal = row.target.text == "internal";
    if (At(TokenKind::kLeftBracket)) {
      Advance();
      row.guard = ParseGuard();
      Expect(TokenKind::kRightBracket, "']' closing the guard");
    }
    if (At(TokenKind::kSlash)) {
      Advance();
      ParseActionList(row.actions, row.raises);
    }
    if (AtWord("retry")) {
      const Token& retry_token = Advance();
      ast::Retry retry;
      retry.position = PositionOf(retry_token);
      if (At(TokenKind::kIdentifier)) retry.counter = ExpectName("the retry counter's name");
      const Token& count = Expect(TokenKind::kNumber, "the number of attempts",
                                  "write `retry 3 then FallbackState` or `retry name 3 then S`");
      retry.count = NumberLiteral(count);
      ExpectWord("then", "write `retry 3 then FallbackState`");
      retry.fallback = ExpectName("the fallback state");
      if (At(TokenKind::kSlash)) {
        Advance();
        ParseActionList(retry.actions, retry.raises);
      }
      row.retry = std::move(retry);
    }
    if (!Peek().first_on_line && !At(TokenKind::kEnd)) {
      Expected("the end of the transition",
               row.guard || !row.actions.empty()
                   ? "the order is `Source --Event--> Target [guard] / actions retry N then S`"
                   : "a guard goes in [brackets], actions after '/'");
    }
    result_.transitions.push_back(std::move(row));
  }

  // ---- calls, guards, literals ---------------------------------------------------------------
  // `a, raise E, b(x: 1 m)`: behaviour calls into `calls`, `raise` items into `raises`.
  void ParseActionList(std::vector<ast::Call>& calls, std::vector<ast::Call>& raises) {
    while (true) {
      if (AtWord("raise") && Peek(1).kind == TokenKind::kIdentifier && !Peek(1).first_on_line) {
        Advance();
        raises.push_back(ParseCall("the event to raise"));
      } else {
        calls.push_back(ParseCall("an action"));
      }
      if (!At(TokenKind::kComma)) break;
      Advance();
    }
  }

  std::vector<ast::Call> ParseCallList(const char* what) {
    std::vector<ast::Call> calls;
    while (true) {
      calls.push_back(ParseCall(what));
      if (!At(TokenKind::kComma)) break;
      Advance();
    }
    return calls;
  }

  ast::Call ParseCall(const char* what) {
    const Token& first = Peek();
    ast::Call call;
    call.name = ExpectName(what);
    if (At(TokenKind::kLeftParen)) {
      Advance();
      if (!At(TokenKind::kRightParen)) {
        while (true) {
          ast::Argument argument;
          if (At(TokenKind::kIdentifier) && Peek(1).kind == TokenKind::kColon) {
            argument.name = ExpectName("a parameter name");
            Advance();
          }
          argument.value = ParseLiteral();
          call.arguments.push_back(std::move(argument));
          if (!At(TokenKind::kComma)) break;
          Advance();
        }
      }
      Expect(TokenKind::kRightParen, "',' or ')'");
    }
    call.position = SpanFrom(first);
    return call;
  }

  ast::Guard ParseGuard() {
    ast::Guard guard;
    const Token& first = Peek();
    ParseOr(guard, 1);
    guard.position = SpanFrom(first);
    // The text as written, with runs of whitespace (line breaks included) collapsed.
    if (position_ > 0) {
      const Token& last = tokens_[position_ - 1];
      const char* begin = first.text.data();
      const char* end = last.text.data() + last.text.size();
      if (begin != nullptr && end >= begin) {
        for (std::string_view piece(begin, static_cast<std::size_t>(end - begin)); char c : piece) {
          const bool space = c == ' ' || c == '\t' || c == '\n' || c == '\r';
          if (space) {
            if (!guard.text.empty() && guard.text.back() != ' ') guard.text += ' ';
          } else {
            guard.text += c;
          }
        }
      }
    }
    return guard;
  }

  int AddNode(ast::Guard& guard, ast::GuardNode node) {
    if (static_cast<int>(guard.nodes.size()) >= kMaxGuardNodes) {
      diagnostics_.Error(
          "E004", {file_, Peek().line, Peek().column}, 1,
          "guard expression is too large (more than " + std::to_string(kMaxGuardNodes) + " terms)",
          "split the condition into a guard behaviour", source_);
      throw SyntaxError{};
    }
    guard.nodes.push_back(node);
    return static_cast<int>(guard.nodes.size()) - 1;
  }

  int ParseOr(ast::Guard& guard, int depth) {
    int left = ParseAnd(guard, depth);
    while (At(TokenKind::kOrOr)) {
      Advance();
      const int right = ParseAnd(guard, depth);
      left = AddNode(guard, {ast::GuardNode::Kind::kOr, -1, left, right});
    }
    return left;
  }
  int ParseAnd(ast::Guard& guard, int depth) {
    int left = ParseUnary(guard, depth);
    while (At(TokenKind::kAndAnd)) {
      Advance();
      const int right = ParseUnary(guard, depth);
      left = AddNode(guard, {ast::GuardNode::Kind::kAnd, -1, left, right});
    }
    return left;
  }
  int ParseUnary(ast::Guard& guard, int depth) {
    if (depth > kMaxGuardDepth) {
      diagnostics_.Error("E004", {file_, Peek().line, Peek().column}, 1,
                         "guard expression nested too deeply (more than " +
                             std::to_string(kMaxGuardDepth) + " levels)",
                         "simplify the condition", source_);
      throw SyntaxError{};
    }
    if (At(TokenKind::kBang)) {
      Advance();
      const int operand = ParseUnary(guard, depth + 1);
      return AddNode(guard, {ast::GuardNode::Kind::kNot, -1, operand, -1});
    }
    if (At(TokenKind::kLeftParen)) {
      Advance();
      const int inner = ParseOr(guard, depth + 1);
      Expect(TokenKind::kRightParen, "')'");
      return inner;
    }
    if (!At(TokenKind::kIdentifier)) Expected("a guard (a name, '!' or '(')");
    guard.calls.push_back(ParseCall("a guard"));
    return AddNode(guard,
                   {ast::GuardNode::Kind::kCall, static_cast<int>(guard.calls.size()) - 1, -1, -1});
  }

  ast::Literal NumberLiteral(const Token& token) {
    ast::Literal literal;
    literal.kind = ast::Literal::Kind::kNumber;
    literal.is_integer = token.is_integer;
    literal.position = PositionOf(token);
    const char* begin = token.text.data();
    const char* end = begin + token.text.size();
    if (token.is_integer) {
      const auto [pointer, error] = std::from_chars(begin, end, literal.integer);
      if (error != std::errc() || pointer != end) {
        diagnostics_.Error("E031", {file_, token.line, token.column}, PositionOf(token).length,
                           "number " + std::string(token.text) + " is out of range", "", source_);
        literal.integer = 0;
      }
      literal.number = static_cast<double>(literal.integer);
    } else {
      const auto [pointer, error] = std::from_chars(begin, end, literal.number);
      if (error != std::errc() || pointer != end) {
        diagnostics_.Error("E031", {file_, token.line, token.column}, PositionOf(token).length,
                           "number " + std::string(token.text) + " is out of range", "", source_);
        literal.number = 0.0;
      }
    }
    return literal;
  }

  // A number with an optional unit on the same line.
  ast::Literal ParseQuantity(const std::string& what) {
    if (!At(TokenKind::kNumber)) Expected(what);
    const Token& number = Advance();
    ast::Literal literal = NumberLiteral(number);
    ParseUnitInto(literal, number);
    return literal;
  }

  void ParseUnitInto(ast::Literal& literal, const Token& number) {
    const Token& next = Peek();
    if (next.first_on_line) return;
    if (next.kind == TokenKind::kPercent) {
      Advance();
      literal.unit = "%";
      literal.unit_position = PositionOf(next);
    } else if (next.kind == TokenKind::kIdentifier) {
      std::string unit(next.text);
      if (unit == "then") return;
      Advance();
      if (At(TokenKind::kSlash) && !Peek().space_before && Peek(1).kind == TokenKind::kIdentifier &&
          !Peek(1).space_before) {
        Advance();
        unit += "/" + std::string(Advance().text);
      }
      literal.unit_position = SpanFrom(next);
      if (FindUnit(unit) == nullptr) {
        diagnostics_.Error("E025", {file_, next.line, next.column}, literal.unit_position.length,
                           "unknown unit '" + unit + "'",
                           "units are m, cm, mm, s, ms, min, Hz, %, rad, deg, m/s, cm/s, "
                           "rad/s, deg/s",
                           source_);
        throw SyntaxError{};
      }
      literal.unit = unit;
    } else {
      return;
    }
    literal.position = SpanFrom(number);
  }

  ast::Literal ParseLiteral() {
    const Token& token = Peek();
    if (token.kind == TokenKind::kNumber) return ParseQuantity("a value");
    ast::Literal literal;
    literal.position = PositionOf(token);
    if (token.kind == TokenKind::kString) {
      Advance();
      literal.kind = ast::Literal::Kind::kString;
      literal.text = Unquote(token.text);
      return literal;
    }
    if (AtWord("true") || AtWord("false")) {
      Advance();
      literal.kind = ast::Literal::Kind::kBoolean;
      literal.boolean = token.text == "true";
      return literal;
    }
    if (token.kind == TokenKind::kIdentifier && Peek(1).kind != TokenKind::kColon) {
      Advance();
      literal.param = std::string(token.text);
      return literal;
    }
    Expected(
        "a value (a number with its unit, true, false or a string)",
        token.kind == TokenKind::kIdentifier ? "named arguments are written `name: value`" : "");
  }

  static std::string Unquote(std::string_view quoted) {
    std::string text;
    for (std::size_t i = 1; i + 1 < quoted.size(); ++i) {
      if (quoted[i] == '\\' && i + 2 < quoted.size()) ++i;
      text += quoted[i];
    }
    return text;
  }

  std::string_view source_;
  const std::string& file_;
  Diagnostics& diagnostics_;
  std::vector<Token> tokens_;
  std::size_t position_ = 0;
  ast::MissionFile result_;
};

}  // namespace

ast::MissionFile ParseMission(std::string_view source, const std::string& file,
                              Diagnostics& diagnostics) {
  return Parser(source, file, diagnostics).Run();
}

}  // namespace sortie::dsl
