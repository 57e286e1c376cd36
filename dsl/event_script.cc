#include "dsl/event_script.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "dsl/parser.h"
#include "dsl/text.h"

namespace sortie::dsl {

namespace {

bool IsName(std::string_view text) {
  if (text.empty() || std::isdigit(static_cast<unsigned char>(text[0]))) return false;
  return std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

// Splits "a: 1 m, b: \"x, y\"" at top-level commas.
std::vector<std::string_view> SplitArguments(std::string_view text) {
  std::vector<std::string_view> parts;
  bool in_string = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '"') in_string = !in_string;
    if (text[i] == ',' && !in_string) {
      parts.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  parts.push_back(text.substr(start));
  return parts;
}

// A duration literal ("3.5 s", "200 ms", "1 min").
std::optional<double> ParseDuration(std::string_view text, std::string* error) {
  const auto value = ParseLiteral(text, error);
  if (!value) return std::nullopt;
  if (value->type != ValueType::kNumber || value->dimension != Dimension::kTime) {
    *error = "expected a duration such as '3.5 s', got '" + std::string(text) + "'";
    return std::nullopt;
  }
  if (!std::isfinite(value->number) || value->number < 0.0) {
    *error = "time '" + std::string(TrimSpaces(text)) + "' must be finite and not negative";
    return std::nullopt;
  }
  return value->number;
}

}  // namespace

std::optional<Value> ParseLiteral(std::string_view text, std::string* error) {
  text = TrimSpaces(text);
  if (text == "true" || text == "false") return Value::Boolean(text == "true");
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') {
    return Value::String(std::string(text.substr(1, text.size() - 2)));
  }
  std::size_t end = 0;
  if (end < text.size() && (text[end] == '-' || text[end] == '+')) ++end;
  bool is_integer = true;
  while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) ||
                               text[end] == '.' || text[end] == 'e' || text[end] == 'E' ||
                               ((text[end] == '-' || text[end] == '+') &&
                                (text[end - 1] == 'e' || text[end - 1] == 'E')))) {
    if (!std::isdigit(static_cast<unsigned char>(text[end]))) is_integer = false;
    ++end;
  }
  const std::string number_text(text.substr(0, end));
  char* parsed_end = nullptr;
  const double number = std::strtod(number_text.c_str(), &parsed_end);
  if (number_text.empty() || parsed_end != number_text.c_str() + number_text.size()) {
    *error = "expected a value (number with unit, integer, true/false or \"text\"), got '" +
             std::string(text) + "'";
    return std::nullopt;
  }
  const std::string_view unit = TrimSpaces(text.substr(end));
  if (unit.empty() && is_integer) {
    // Whole, or refused: strtoll would clamp 99999999999999999999 to INT64_MAX.
    const std::size_t sign = number_text.front() == '+' ? 1 : 0;
    std::int64_t integer = 0;
    const auto [parsed, status] = std::from_chars(number_text.data() + sign,
                                                  number_text.data() + number_text.size(), integer);
    if (status != std::errc() || parsed != number_text.data() + number_text.size()) {
      *error = "integer '" + number_text + "' is out of range (-9223372036854775808 to " +
               "9223372036854775807)";
      return std::nullopt;
    }
    return Value::Integer(integer);
  }
  // strtod reads 1e999 as infinity (nan and inf are not read as numbers at all): refused, as
  // is a finite number that overflows in its unit's conversion (1e307 min).
  const auto not_finite = [&] {
    *error = "number '" + std::string(text) + "' is out of range (not a finite number)";
    return std::nullopt;
  };
  if (!std::isfinite(number)) return not_finite();
  if (unit.empty()) return Value::Number(number);
  const UnitInfo* info = FindUnit(unit);
  if (info == nullptr) {
    *error = "unknown unit '" + std::string(unit) + "' in '" + std::string(text) + "'";
    return std::nullopt;
  }
  if (!std::isfinite(number * info->to_si)) return not_finite();
  return Value::Number(number * info->to_si, info->dimension);
}

std::optional<EventCall> ParseEventCall(std::string_view text, std::string* error) {
  text = TrimSpaces(text);
  EventCall call;
  const std::size_t paren = text.find('(');
  call.name = std::string(TrimSpaces(text.substr(0, paren)));
  if (!IsName(call.name)) {
    *error = "expected an event name, got '" + std::string(text) + "'";
    return std::nullopt;
  }
  if (paren == std::string_view::npos) return call;
  if (text.back() != ')') {
    *error = "missing ')' after the arguments of " + call.name;
    return std::nullopt;
  }
  const std::string_view inside = TrimSpaces(text.substr(paren + 1, text.size() - paren - 2));
  if (inside.empty()) return call;
  for (std::string_view part : SplitArguments(inside)) {
    const std::size_t colon = part.find(':');
    if (colon == std::string_view::npos) {
      *error = "argument '" + std::string(TrimSpaces(part)) + "' of " + call.name +
               " needs a name: write 'name: value'";
      return std::nullopt;
    }
    const std::string name(TrimSpaces(part.substr(0, colon)));
    if (!IsName(name)) {
      *error = "bad argument name '" + name + "' in " + call.name;
      return std::nullopt;
    }
    const auto value = ParseLiteral(part.substr(colon + 1), error);
    if (!value) return std::nullopt;
    call.arguments.emplace_back(name, *value);
  }
  return call;
}

std::string ResolveEventCall(const MissionModel& model, const EventCall& call, int* event,
                             std::vector<Value>* arguments) {
  const int index = model.FindEvent(call.name);
  if (index < 0) return "mission " + model.name + " declares no event '" + call.name + "'";
  const Event& declared = model.events[static_cast<std::size_t>(index)];
  for (const auto& argument : call.arguments) {
    // Not a structured binding: clang 14 cannot capture one in a lambda.
    const std::string& name = argument.first;
    const bool known = std::any_of(declared.parameters.begin(), declared.parameters.end(),
                                   [&](const Parameter& p) { return p.name == name; });
    if (!known) return declared.name + " has no parameter '" + name + "'";
  }
  std::vector<Value> ordered;
  for (const Parameter& parameter : declared.parameters) {
    const auto it = std::find_if(call.arguments.begin(), call.arguments.end(),
                                 [&](const auto& a) { return a.first == parameter.name; });
    if (it == call.arguments.end()) {
      return declared.name + " is missing argument '" + parameter.name + "'";
    }
    Value value = it->second;
    // An integer literal for a dimensionless number parameter is that number.
    if (parameter.type == ValueType::kNumber && value.type == ValueType::kInteger &&
        parameter.dimension == Dimension::kNone) {
      value = Value::Number(value.number);
    }
    ordered.push_back(std::move(value));
  }
  // Types and dimensions: the engine's own check, so a script and a posted event agree.
  if (std::string mismatch = CheckEventArguments(model, index, ordered); !mismatch.empty()) {
    return mismatch;
  }
  *event = index;
  *arguments = std::move(ordered);
  return "";
}

std::string PostEventCall(Engine& engine, const EventCall& call) {
  int event = -1;
  std::vector<Value> arguments;
  std::string refusal = ResolveEventCall(engine.model(), call, &event, &arguments);
  if (!refusal.empty()) {
    engine.RefuseOperatorEvent(call.name, refusal);
    return refusal;
  }
  engine.Post(event, std::move(arguments));
  return "";
}

std::optional<EventScript> ParseEventScript(std::string_view text, const std::string& file,
                                            std::string* error) {
  EventScript script;
  for (const ScriptLine& script_line : ScriptLines(text)) {
    const int line_number = script_line.number;
    const std::string_view line = script_line.text;
    auto fail = [&](const std::string& reason) {
      *error = file + ":" + std::to_string(line_number) + ": " + reason;
      return std::nullopt;
    };
    ScriptEntry entry;
    entry.line = line_number;
    std::string reason;
    std::string_view rest = line;
    if (rest.starts_with("once ")) {
      entry.once = true;
      rest = TrimSpaces(rest.substr(5));
    }
    if (rest.starts_with("at ")) {
      if (entry.once) return fail("'once' applies to 'on enter' lines only");
      rest = TrimSpaces(rest.substr(3));
      // The duration ends where the event name starts: after its unit word.
      const std::size_t space1 = rest.find(' ');
      const std::size_t space2 =
          space1 == std::string_view::npos ? space1 : rest.find(' ', space1 + 1);
      if (space2 == std::string_view::npos) return fail("expected 'at TIME UNIT EVENT'");
      const auto time = ParseDuration(rest.substr(0, space2), &reason);
      if (!time) return fail(reason);
      entry.trigger = ScriptEntry::Trigger::kAt;
      entry.time = *time;
      rest = TrimSpaces(rest.substr(space2));
    } else if (rest.starts_with("on enter ")) {
      rest = TrimSpaces(rest.substr(9));
      const std::size_t space = rest.find(' ');
      if (space == std::string_view::npos) return fail("expected 'on enter STATE EVENT'");
      entry.trigger = ScriptEntry::Trigger::kOnEnter;
      entry.state = std::string(rest.substr(0, space));
      if (!IsName(entry.state)) return fail("expected a state name after 'on enter'");
      rest = TrimSpaces(rest.substr(space));
      if (rest.starts_with("after ")) {
        rest = TrimSpaces(rest.substr(6));
        const std::size_t space1 = rest.find(' ');
        const std::size_t space2 =
            space1 == std::string_view::npos ? space1 : rest.find(' ', space1 + 1);
        if (space2 == std::string_view::npos) return fail("expected 'after TIME UNIT EVENT'");
        const auto delay = ParseDuration(rest.substr(0, space2), &reason);
        if (!delay) return fail(reason);
        entry.delay = *delay;
        rest = TrimSpaces(rest.substr(space2));
      }
    } else {
      return fail("expected 'at TIME EVENT' or 'on enter STATE EVENT', got '" + std::string(line) +
                  "'");
    }
    auto call = ParseEventCall(rest, &reason);
    if (!call) return fail(reason);
    entry.call = std::move(*call);
    script.entries.push_back(std::move(entry));
  }
  std::stable_sort(script.entries.begin(), script.entries.end(),
                   [](const ScriptEntry& a, const ScriptEntry& b) {
                     const bool a_timed = a.trigger == ScriptEntry::Trigger::kAt;
                     const bool b_timed = b.trigger == ScriptEntry::Trigger::kAt;
                     return a_timed && b_timed && a.time < b.time;
                   });
  return script;
}

std::vector<ScriptProblem> CheckEventScript(const MissionModel& model, const EventScript& script) {
  std::vector<ScriptProblem> problems;
  for (const ScriptEntry& entry : script.entries) {
    if (entry.trigger == ScriptEntry::Trigger::kOnEnter && model.FindState(entry.state) < 0) {
      problems.push_back({"E010", entry.line, entry.state, "unknown state '" + entry.state + "'",
                          "mission " + model.name + " has no such state"});
    }
    if (model.FindEvent(entry.call.name) < 0) {
      problems.push_back({"E011", entry.line, entry.call.name,
                          "unknown event '" + entry.call.name + "'",
                          "mission " + model.name + " declares no such event"});
      continue;
    }
    int event = -1;
    std::vector<Value> arguments;
    const std::string reason = ResolveEventCall(model, entry.call, &event, &arguments);
    if (!reason.empty()) {
      problems.push_back({"E043", entry.line, entry.call.name, reason,
                          "arguments are named: `Go(x: 1 m, yaw: 90 deg)`"});
    }
  }
  return problems;
}

EventScriptRunner::EventScriptRunner(EventScript script, Engine& engine)
    : script_(std::move(script)), engine_(engine), done_(script_.entries.size(), false) {}

void EventScriptRunner::Record(const TraceRecord& record) {
  const bool entered = (record.kind == TraceRecord::Kind::kNote && record.event == "started") ||
                       record.kind == TraceRecord::Kind::kRetryExhausted ||
                       (record.kind == TraceRecord::Kind::kFired && record.detail != "internal");
  if (!entered) return;
  for (std::size_t i = 0; i < script_.entries.size(); ++i) {
    const ScriptEntry& entry = script_.entries[i];
    if (entry.trigger != ScriptEntry::Trigger::kOnEnter || entry.state != record.to) continue;
    if (entry.once && done_[i]) continue;
    done_[i] = true;
    if (entry.delay > 0.0) {
      delayed_.push_back({record.time + entry.delay, i});
    } else {
      PostEventCall(engine_, entry.call);
    }
  }
}

void EventScriptRunner::Poll(double now) {
  for (std::size_t i = 0; i < script_.entries.size(); ++i) {
    const ScriptEntry& entry = script_.entries[i];
    if (entry.trigger != ScriptEntry::Trigger::kAt || done_[i] || entry.time > now) continue;
    done_[i] = true;
    PostEventCall(engine_, entry.call);
  }
  std::vector<Due> still;
  for (const Due& due : delayed_) {
    if (due.time <= now) {
      PostEventCall(engine_, script_.entries[due.entry].call);
    } else {
      still.push_back(due);
    }
  }
  delayed_ = std::move(still);
}

std::size_t EventScriptRunner::pending() const {
  std::size_t count = delayed_.size();
  for (std::size_t i = 0; i < script_.entries.size(); ++i) {
    if (script_.entries[i].trigger == ScriptEntry::Trigger::kAt && !done_[i]) ++count;
  }
  return count;
}

}  // namespace sortie::dsl
