#include "dsl/scenario.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>

#include "base/xml_escape.h"
#include "dsl/scenario_host.h"
#include "dsl/text.h"
#include "dsl/text_trace_sink.h"
#include "dsl/vector_trace_sink.h"

namespace sortie::dsl {

namespace {

std::vector<std::string> Words(std::string_view text) {
  std::vector<std::string> words;
  std::istringstream in{std::string(text)};
  std::string word;
  while (in >> word) words.push_back(word);
  return words;
}

// "A --E--> B" -> from, event, to.
bool ParseArrow(std::string_view text, std::string* from, std::string* event, std::string* to) {
  const std::size_t tail = text.find("--");
  const std::size_t head = text.find("-->", tail == std::string_view::npos ? 0 : tail + 2);
  if (tail == std::string_view::npos || head == std::string_view::npos) return false;
  *from = std::string(TrimSpaces(text.substr(0, tail)));
  *event = std::string(TrimSpaces(text.substr(tail + 2, head - tail - 2)));
  *to = std::string(TrimSpaces(text.substr(head + 3)));
  return !from->empty() && !event->empty() && !to->empty();
}

}  // namespace

std::optional<ScenarioFile> ParseScenarioFile(std::string_view text, const std::string& file,
                                              std::string* error) {
  ScenarioFile result;
  result.file = file;
  int mission_line = 0;
  result.scenarios.emplace_back();
  result.scenarios.back().file = file;
  Scenario* current = &result.scenarios.back();
  for (const ScriptLine& script_line : ScriptLines(text)) {
    const int line_number = script_line.number;
    const std::string_view line = script_line.text;
    auto fail = [&](const std::string& reason) -> std::optional<ScenarioFile> {
      *error = file + ":" + std::to_string(line_number) + ": " + reason;
      return std::nullopt;
    };
    const std::vector<std::string> words = Words(line);
    ScenarioStep step;
    step.line = line_number;
    step.text = std::string(line);
    std::string reason;
    const std::string& verb = words[0];
    if (verb == "mission") {
      if (words.size() != 2) return fail("expected 'mission PATH'");
      if (mission_line > 0) {
        return fail("a second 'mission' line (the first is line " + std::to_string(mission_line) +
                    "); one file tests one mission");
      }
      mission_line = line_number;
      result.mission = words[1];
      continue;
    }
    if (verb == "scenario") {
      const std::string name(TrimSpaces(line.substr(8)));
      if (name.empty()) return fail("expected 'scenario NAME'");
      for (const Scenario& other : result.scenarios) {
        if (other.name == name) {
          return fail("scenario '" + name + "' is named twice (line " + std::to_string(other.line) +
                      ")");
        }
      }
      if (!current->steps.empty() || !current->name.empty()) {
        result.scenarios.emplace_back();
        result.scenarios.back().file = file;
        current = &result.scenarios.back();
      }
      current->name = name;
      current->line = line_number;
      continue;
    }
    if (verb == "guard" || verb == "internal") {
      const std::size_t equals = line.find('=');
      if (equals == std::string_view::npos) return fail("expected '" + verb + " NAME = OUTCOME'");
      step.name = std::string(TrimSpaces(line.substr(verb.size(), equals - verb.size())));
      std::string_view outcome = TrimSpaces(line.substr(equals + 1));
      if (verb == "guard") {
        step.kind = ScenarioStep::Kind::kGuard;
        if (outcome != "pass" && outcome != "fail") return fail("guard outcome is pass or fail");
        step.flag = outcome == "pass";
      } else {
        step.kind = ScenarioStep::Kind::kInternal;
        const std::size_t paren = outcome.find('(');
        const std::string_view mode = TrimSpaces(outcome.substr(0, paren));
        if (mode == "idle")
          step.firing = 0;
        else if (mode == "fire")
          step.firing = 1;
        else if (mode == "once")
          step.firing = 2;
        else
          return fail("internal outcome is fire, once or idle");
        if (paren != std::string_view::npos) {
          auto call = ParseEventCall("Arguments" + std::string(outcome.substr(paren)), &reason);
          if (!call) return fail(reason);
          step.call = std::move(*call);
        }
      }
    } else if (verb == "post") {
      step.kind = ScenarioStep::Kind::kPost;
      auto call = ParseEventCall(TrimSpaces(line.substr(4)), &reason);
      if (!call) return fail(reason);
      step.call = std::move(*call);
    } else if (verb == "tick") {
      step.kind = ScenarioStep::Kind::kTick;
      if (words.size() > 2) return fail("expected 'tick [N]'");
      long long count = 1;
      if (words.size() == 2) {
        char* end = nullptr;
        count = std::strtoll(words[1].c_str(), &end, 10);
        if (end == nullptr || *end != '\0') count = 0;
      }
      if (count <= 0 || count > 10'000'000) {
        return fail("tick count must be a whole number from 1 to 10000000");
      }
      step.count = static_cast<int>(count);
    } else if (verb == "advance") {
      step.kind = ScenarioStep::Kind::kAdvance;
      const auto value = ParseLiteral(TrimSpaces(line.substr(7)), &reason);
      if (!value) return fail(reason);
      if (value->dimension != Dimension::kTime || value->number < 0) {
        return fail("advance takes a duration such as '2 s'");
      }
      step.seconds = value->number;
    } else if (verb == "expect") {
      if (words.size() < 2) return fail("expect what? (state, fired, rejected, ...)");
      const std::string& what = words[1];
      const std::string_view rest = TrimSpaces(line.substr(line.find(what) + what.size()));
      if (what == "state") {
        step.kind = ScenarioStep::Kind::kExpectState;
        if (words.size() != 3) return fail("expected 'expect state STATE'");
        step.name = words[2];
      } else if (what == "fired" || what == "retry-exhausted") {
        step.kind = what == "fired" ? ScenarioStep::Kind::kExpectFired
                                    : ScenarioStep::Kind::kExpectRetryExhausted;
        if (!ParseArrow(rest, &step.from, &step.event, &step.to)) {
          return fail("expected 'expect " + what + " FROM --EVENT--> TO'");
        }
      } else if (what == "rejected") {
        step.kind = ScenarioStep::Kind::kExpectRejected;
        if (words.size() < 5 || words[3] != "in") {
          return fail("expected 'expect rejected EVENT in STATE [because \"TEXT\"]'");
        }
        step.event = words[2];
        step.name = words[4];
        const std::size_t because = rest.find("because");
        if (because != std::string_view::npos) {
          std::string_view quoted = TrimSpaces(rest.substr(because + 7));
          if (quoted.size() < 2 || quoted.front() != '"' || quoted.back() != '"') {
            return fail("because takes a \"quoted\" text");
          }
          step.because = std::string(quoted.substr(1, quoted.size() - 2));
        }
      } else if (what == "refused") {
        step.kind = ScenarioStep::Kind::kExpectRefused;
        if (words.size() != 3) return fail("expected 'expect refused EVENT'");
        step.event = words[2];
      } else if (what == "timeout") {
        step.kind = ScenarioStep::Kind::kExpectTimeout;
        if (words.size() != 4 || words[2] != "in")
          return fail("expected 'expect timeout in STATE'");
        step.name = words[3];
      } else if (what == "finished") {
        step.kind = ScenarioStep::Kind::kExpectFinished;
      } else if (what == "action") {
        step.kind = ScenarioStep::Kind::kExpectAction;
        if (words.size() == 3) {
          step.count = -1;
        } else if (words.size() == 5 && (words[4] == "times" || words[4] == "time")) {
          const std::string& number = words[3];
          int count = -1;
          const auto [end, status] =
              std::from_chars(number.data(), number.data() + number.size(), count);
          if (status != std::errc() || end != number.data() + number.size() || count < 0) {
            return fail(
                "expected a whole number of times (0 or more) in 'expect action NAME N "
                "times', got '" +
                number + "'");
          }
          step.count = count;
        } else {
          return fail("expected 'expect action NAME [N times]'");
        }
        step.name = words[2];
      } else {
        return fail("unknown expectation '" + what + "'");
      }
    } else {
      return fail("unknown step '" + verb + "'");
    }
    current->steps.push_back(std::move(step));
  }
  if (result.mission.empty()) {
    *error = file + ": missing 'mission PATH' line";
    return std::nullopt;
  }
  // A file of named scenarios has no unnamed prelude unless steps came before the first name.
  if (result.scenarios.size() > 1 && result.scenarios.front().name.empty() &&
      result.scenarios.front().steps.empty()) {
    result.scenarios.erase(result.scenarios.begin());
  }
  for (Scenario& scenario : result.scenarios) scenario.mission = result.mission;
  return result;
}

std::optional<Scenario> ParseScenario(std::string_view text, const std::string& file,
                                      std::string* error) {
  std::optional<ScenarioFile> parsed = ParseScenarioFile(text, file, error);
  if (!parsed) return std::nullopt;
  if (parsed->scenarios.size() != 1) {
    *error = file + ": holds " + std::to_string(parsed->scenarios.size()) +
             " scenarios; this reader takes one (ParseScenarioFile reads them all)";
    return std::nullopt;
  }
  return std::move(parsed->scenarios.front());
}

std::vector<std::string> CheckScenario(const Scenario& scenario, const MissionModel& model) {
  std::vector<std::string> errors;
  const auto where = [&](const ScenarioStep& step) {
    return scenario.file + ":" + std::to_string(step.line) + ": ";
  };
  const auto state = [&](const ScenarioStep& step, const std::string& name) {
    if (model.FindState(name) < 0) {
      errors.push_back(where(step) + "unknown state '" + name + "' (mission " + model.name +
                       " has no such state)");
    }
  };
  const auto event = [&](const ScenarioStep& step, const std::string& name) {
    if (model.FindEvent(name) < 0) {
      errors.push_back(where(step) + "unknown event '" + name + "' (mission " + model.name +
                       " declares no such event)");
    }
  };
  // What `expect action` counts: the behaviours the engine runs as actions (BehaviourHost::
  // RunAction) — entry and exit actions, row actions and retry fallback actions.
  const auto action = [&](const ScenarioStep& step, const std::string& name) {
    const auto named = [&](const std::vector<BehaviourCall>& calls) {
      return std::any_of(calls.begin(), calls.end(),
                         [&](const BehaviourCall& call) { return call.name == name; });
    };
    const bool in_states =
        std::any_of(model.states.begin(), model.states.end(),
                    [&](const State& s) { return named(s.entry) || named(s.exit); });
    const bool in_rows =
        std::any_of(model.transitions.begin(), model.transitions.end(), [&](const Transition& t) {
          return named(t.actions) || (t.retry && named(t.retry->actions));
        });
    if (!in_states && !in_rows) {
      errors.push_back(where(step) + "unknown action '" + name + "' (mission " + model.name +
                       " runs no such action)");
    }
  };
  // What `guard NAME = ...` scripts: a behaviour in a row's guard (BehaviourHost::EvaluateGuard).
  const auto guard = [&](const ScenarioStep& step, const std::string& name) {
    const bool in_rows =
        std::any_of(model.transitions.begin(), model.transitions.end(), [&](const Transition& t) {
          return t.guard &&
                 std::any_of(t.guard->calls.begin(), t.guard->calls.end(),
                             [&](const BehaviourCall& call) { return call.name == name; });
        });
    if (!in_rows) {
      errors.push_back(where(step) + "unknown guard '" + name + "' (mission " + model.name +
                       " guards no row with it)");
    }
  };
  // What `internal NAME = ...` scripts: a state's `while NAME => Event`
  // (BehaviourHost::PollInternalAction).
  const auto internal = [&](const ScenarioStep& step, const std::string& name) {
    const bool in_states =
        std::any_of(model.states.begin(), model.states.end(), [&](const State& s) {
          return std::any_of(s.internal_actions.begin(), s.internal_actions.end(),
                             [&](const InternalAction& a) { return a.call.name == name; });
        });
    if (!in_states) {
      errors.push_back(where(step) + "unknown internal action '" + name + "' (mission " +
                       model.name + " has no 'while " + name + " => EVENT')");
    }
  };
  for (const ScenarioStep& step : scenario.steps) {
    switch (step.kind) {
      case ScenarioStep::Kind::kGuard:
        guard(step, step.name);
        break;
      case ScenarioStep::Kind::kInternal:
        internal(step, step.name);
        break;
      case ScenarioStep::Kind::kExpectState:
      case ScenarioStep::Kind::kExpectTimeout:
        state(step, step.name);
        break;
      case ScenarioStep::Kind::kExpectFired:
      case ScenarioStep::Kind::kExpectRetryExhausted:
        state(step, step.from);
        event(step, step.event);
        state(step, step.to);
        break;
      case ScenarioStep::Kind::kExpectRejected:
        event(step, step.event);
        state(step, step.name);
        break;
      case ScenarioStep::Kind::kExpectAction:
        action(step, step.name);
        break;
      default:
        break;
    }
  }
  return errors;
}

std::vector<ScenarioRun> RunScenarioFile(const ScenarioFile& file, const MissionModel& model,
                                         const EngineMaker& make_engine) {
  std::vector<ScenarioRun> runs;
  for (const Scenario& scenario : file.scenarios) {
    runs.push_back(RunScenario(scenario, model, make_engine));
  }
  return runs;
}

namespace {

struct JunitCounts {
  int tests = 0, failures = 0, errors = 0;
};

JunitCounts CountJunit(const std::vector<ScenarioRun>& runs) {
  JunitCounts counts;
  for (const ScenarioRun& run : runs) {
    ++counts.tests;
    if (!run.errors.empty()) {
      ++counts.errors;
    } else if (run.failed() > 0) {
      ++counts.failures;
    }
  }
  return counts;
}

std::string JunitTotals(const JunitCounts& c) {
  return "tests=\"" + std::to_string(c.tests) + "\" failures=\"" + std::to_string(c.failures) +
         "\" errors=\"" + std::to_string(c.errors) + "\"";
}

std::string JunitSuiteXml(const ScenarioFile& file, const std::vector<ScenarioRun>& runs,
                          const std::string& engine, const std::string& suite_name) {
  std::string out = "  <testsuite name=\"" + XmlEscape(suite_name) + "\" " +
                    JunitTotals(CountJunit(runs)) + ">\n";
  for (std::size_t i = 0; i < runs.size() && i < file.scenarios.size(); ++i) {
    const Scenario& scenario = file.scenarios[i];
    const ScenarioRun& run = runs[i];
    const std::string name = scenario.name.empty() ? file.file : scenario.name;
    out += "    <testcase classname=\"" + XmlEscape(file.mission + " [" + engine + "]") +
           "\" name=\"" + XmlEscape(name) + "\">\n";
    if (!run.errors.empty()) {
      std::string text;
      for (const std::string& e : run.errors) text += e + "\n";
      out += "      <error message=\"" + XmlEscape(run.errors.front()) + "\">" + XmlEscape(text) +
             "</error>\n";
    } else if (run.failed() > 0) {
      std::string text, first;
      for (const ExpectationResult& r : run.results) {
        if (r.passed) continue;
        const std::string line =
            scenario.file + ":" + std::to_string(r.line) + ": " + r.text + ": " + r.failure;
        if (first.empty()) first = line;
        text += line + "\n";
      }
      if (run.first_failure_record >= 0) text += TraceAround(run.trace, run.first_failure_record);
      out +=
          "      <failure message=\"" + XmlEscape(first) + "\">" + XmlEscape(text) + "</failure>\n";
    }
    out += "    </testcase>\n";
  }
  out += "  </testsuite>\n";
  return out;
}

}  // namespace

std::string FormatJunit(const ScenarioFile& file, const std::vector<ScenarioRun>& runs,
                        const std::string& engine) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites " +
         JunitTotals(CountJunit(runs)) + ">\n" + JunitSuiteXml(file, runs, engine, file.file) +
         "</testsuites>\n";
}

std::string FormatJunit(const std::vector<JunitSuite>& suites) {
  JunitCounts total;
  std::string body;
  for (const JunitSuite& suite : suites) {
    const JunitCounts c = CountJunit(*suite.runs);
    total.tests += c.tests;
    total.failures += c.failures;
    total.errors += c.errors;
    body += JunitSuiteXml(*suite.file, *suite.runs, suite.engine,
                          suite.file->file + " [" + suite.engine + "]");
  }
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites " + JunitTotals(total) + ">\n" +
         body + "</testsuites>\n";
}

int ScenarioRun::passed() const {
  int n = 0;
  for (const auto& r : results) n += r.passed ? 1 : 0;
  return n;
}
int ScenarioRun::failed() const { return static_cast<int>(results.size()) - passed(); }

ScenarioRun RunScenario(const Scenario& scenario, const MissionModel& model,
                        const EngineMaker& make_engine) {
  ScenarioRun run;
  run.errors = CheckScenario(scenario, model);
  if (!run.errors.empty()) {
    // Reported as errors (the scenario is wrong), and as failed results for readers that only
    // count results.
    for (const std::string& e : run.errors) {
      ExpectationResult result;
      result.text = "(error)";
      result.failure = e;
      run.results.push_back(std::move(result));
    }
    return run;
  }
  ScriptedHost host;
  ManualClock clock;
  VectorTraceSink sink;
  std::unique_ptr<Engine> engine = make_engine(model, host, clock);
  engine->AddSink(sink);
  engine->Start();
  std::size_t cursor = 0;  // trace expectations match in order, from here on
  const double hz = model.tick_hz > 0 ? model.tick_hz : 50.0;
  // Mission time is counted in whole ticks (tick n is at n / hz), never accumulated in floating
  // point; `advance` ticks at every tick instant it passes and then rests at its end time.
  std::int64_t ticks = 0;
  const auto tick_time = [&](std::int64_t n) { return static_cast<double>(n) / hz; };
  constexpr std::int64_t kMaxTicksPerStep = 10'000'000;
  const std::size_t trace_limit = kMaxScenarioTraceRecords;
  auto find = [&](auto predicate) -> int {
    const auto& records = sink.records();
    for (std::size_t i = cursor; i < records.size(); ++i) {
      if (predicate(records[i])) return static_cast<int>(i);
    }
    return -1;
  };
  for (const ScenarioStep& step : scenario.steps) {
    ExpectationResult result;
    result.line = step.line;
    result.text = step.text;
    int matched = -1;
    switch (step.kind) {
      case ScenarioStep::Kind::kGuard:
        host.SetGuard(step.name, step.flag);
        continue;
      case ScenarioStep::Kind::kInternal: {
        std::vector<Value> arguments;
        if (!step.call.arguments.empty()) {
          // The arguments are those of the event this internal action raises.
          for (const State& state : model.states) {
            for (const InternalAction& internal : state.internal_actions) {
              if (internal.call.name != step.name || !arguments.empty()) continue;
              EventCall call = step.call;
              call.name = model.events[static_cast<std::size_t>(internal.event)].name;
              int event = -1;
              ResolveEventCall(model, call, &event, &arguments);
            }
          }
        }
        host.SetInternal(step.name,
                         step.firing == 0   ? ScriptedHost::Firing::kIdle
                         : step.firing == 1 ? ScriptedHost::Firing::kAlways
                                            : ScriptedHost::Firing::kOnce,
                         arguments);
        continue;
      }
      case ScenarioStep::Kind::kPost:
        PostEventCall(*engine, step.call);
        engine->Drain();
        continue;
      case ScenarioStep::Kind::kTick:
        for (int i = 0; i < step.count && sink.records().size() < trace_limit; ++i) {
          ++ticks;
          clock.Set(std::max(clock.Now(), tick_time(ticks)));
          engine->Tick();
        }
        continue;
      case ScenarioStep::Kind::kAdvance: {
        const double end = clock.Now() + step.seconds;
        std::int64_t done = 0;
        while (tick_time(ticks + 1) <= end + 1e-9 && done++ < kMaxTicksPerStep &&
               sink.records().size() < trace_limit) {
          ++ticks;
          clock.Set(std::max(clock.Now(), tick_time(ticks)));
          engine->Tick();
        }
        if (end > clock.Now()) clock.Set(end);
        continue;
      }
      case ScenarioStep::Kind::kExpectState:
        result.passed = engine->state_name() == step.name;
        if (!result.passed) result.failure = "state is " + engine->state_name();
        break;
      case ScenarioStep::Kind::kExpectFinished:
        result.passed = engine->finished();
        if (!result.passed) result.failure = "still running in " + engine->state_name();
        break;
      case ScenarioStep::Kind::kExpectAction: {
        const int count = host.ActionCount(step.name);
        result.passed = step.count < 0 ? count > 0 : count == step.count;
        if (!result.passed) {
          result.failure = step.name + " ran " + std::to_string(count) + " times";
        }
        break;
      }
      case ScenarioStep::Kind::kExpectFired:
      case ScenarioStep::Kind::kExpectRetryExhausted: {
        const auto kind = step.kind == ScenarioStep::Kind::kExpectFired
                              ? TraceRecord::Kind::kFired
                              : TraceRecord::Kind::kRetryExhausted;
        matched = find([&](const TraceRecord& r) {
          return r.kind == kind && r.from == step.from && r.event == step.event && r.to == step.to;
        });
        break;
      }
      case ScenarioStep::Kind::kExpectRejected:
        matched = find([&](const TraceRecord& r) {
          return r.kind == TraceRecord::Kind::kRejected && r.event == step.event &&
                 r.from == step.name && r.reason.find(step.because) != std::string::npos;
        });
        break;
      case ScenarioStep::Kind::kExpectRefused:
        matched = find([&](const TraceRecord& r) {
          return r.kind == TraceRecord::Kind::kOperatorRefused && r.event == step.event;
        });
        break;
      case ScenarioStep::Kind::kExpectTimeout:
        matched = find([&](const TraceRecord& r) {
          return r.kind == TraceRecord::Kind::kTimeout && r.from == step.name;
        });
        break;
    }
    const bool trace_expectation = step.kind == ScenarioStep::Kind::kExpectFired ||
                                   step.kind == ScenarioStep::Kind::kExpectRetryExhausted ||
                                   step.kind == ScenarioStep::Kind::kExpectRejected ||
                                   step.kind == ScenarioStep::Kind::kExpectRefused ||
                                   step.kind == ScenarioStep::Kind::kExpectTimeout;
    if (trace_expectation) {
      result.passed = matched >= 0;
      if (result.passed) {
        cursor = static_cast<std::size_t>(matched) + 1;
      } else {
        result.failure = "no such record in the trace after #" + std::to_string(cursor);
      }
    }
    if (!result.passed && run.first_failure_record < 0) {
      run.first_failure_record = static_cast<int>(cursor);
    }
    run.results.push_back(std::move(result));
  }
  if (sink.records().size() >= trace_limit) {
    ExpectationResult limit;
    limit.text = "(trace limit)";
    limit.failure = "the trace reached " + std::to_string(trace_limit) +
                    " records; the scenario was stopped (a per-tick action in a long run?)";
    run.results.push_back(std::move(limit));
    run.errors.push_back(scenario.file + ": trace limit of " + std::to_string(trace_limit) +
                         " records reached");
  }
  run.trace = sink.records();
  if (run.first_failure_record >= static_cast<int>(run.trace.size())) {
    run.first_failure_record = static_cast<int>(run.trace.size()) - 1;
  }
  return run;
}

std::string TraceAround(const std::vector<TraceRecord>& trace, int at, int before, int after) {
  std::string out;
  const int begin = std::max(0, at - before);
  const int end = std::min(static_cast<int>(trace.size()), at + after + 1);
  for (int i = begin; i < end; ++i) {
    out += (i == at ? "  >> " : "     ") + FormatTraceRecord(trace[static_cast<std::size_t>(i)]) +
           "\n";
  }
  return out;
}

}  // namespace sortie::dsl
