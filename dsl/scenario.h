// Mission unit tests for users (`sortie test SCENARIO...`; format in docs/scenarios.md): a
// scenario names a mission, scripts the outcomes of its guards and internal actions, posts
// events, advances the mission clock, and states the expected states and trace records. It runs
// on a ScriptedHost (dsl/scenario_host.h) and a ManualClock, on any Engine.
#pragma once

#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dsl/event_script.h"
#include "dsl/interpreter.h"
#include "dsl/trace.h"

namespace sortie::dsl {

struct ScenarioStep {
  enum class Kind {
    kGuard,                 // guard NAME = pass|fail
    kInternal,              // internal NAME = fire|once|idle [(arg: value, ...)]
    kPost,                  // post EVENT(args)
    kTick,                  // tick [N]
    kAdvance,               // advance DURATION (ticking at the mission's tick rate)
    kExpectState,           // expect state S
    kExpectFired,           // expect fired A --E--> B
    kExpectRejected,        // expect rejected E in S [because "TEXT"]
    kExpectRefused,         // expect refused E
    kExpectTimeout,         // expect timeout in S
    kExpectRetryExhausted,  // expect retry-exhausted A --E--> B
    kExpectFinished,        // expect finished
    kExpectAction,          // expect action NAME [N times]
  };
  Kind kind = Kind::kTick;
  int line = 0;
  std::string text;  // the line as written, for reports
  std::string name;  // guard/internal/action name, state for state/timeout, event for rejected
  std::string from, event, to;
  std::string because;
  bool flag = false;  // guard: passes
  int count = 1;      // tick N; action N times (-1: at least once)
  double seconds = 0.0;
  int firing = 0;  // internal: 0 idle, 1 always, 2 once
  EventCall call;  // post; internal (arguments)

  bool is_expectation() const { return kind >= Kind::kExpectState; }
};

struct Scenario {
  std::string file;
  std::string mission;  // path as written (relative to the scenario file's folder)
  std::string name;     // `scenario NAME` ("" for a file of one unnamed scenario)
  int line = 0;         // of the `scenario` line
  std::vector<ScenarioStep> steps;
};

// A scenario file: one `mission PATH` line and one or more scenarios, each started by a
// `scenario NAME` line (steps before the first such line form an unnamed scenario). Every
// scenario is independent: it runs on a fresh engine from the mission's initial state.
struct ScenarioFile {
  std::string file;
  std::string mission;
  std::vector<Scenario> scenarios;  // in file order
};

// nullopt with "FILE:LINE: reason" in `error` on a syntax error (also: a second `mission` line,
// a scenario name used twice, a tick count outside 1..10000000, an action count N of `expect
// action NAME N times` that is not a whole number from 0).
std::optional<ScenarioFile> ParseScenarioFile(std::string_view text, const std::string& file,
                                              std::string* error);

// A file of exactly one scenario (a file of several is an error naming ParseScenarioFile).
std::optional<Scenario> ParseScenario(std::string_view text, const std::string& file,
                                      std::string* error);

// Names in the steps that the mission does not have ("FILE:LINE: unknown state 'X' ..."):
// `expect state X`, `expect timeout in X`, the states and event of `expect fired` /
// `expect retry-exhausted`, `expect rejected E in S`, the action of `expect action NAME` (one
// the mission runs as an entry, exit, row or retry action), the guard of `guard NAME = ...` (one
// in a row's guard) and the internal action of `internal NAME = ...` (a state's `while NAME`).
// An error, not a failed expectation.
std::vector<std::string> CheckScenario(const Scenario& scenario, const MissionModel& model);

// Traces longer than this stop a scenario with an error (bounded memory for `tick 10000000`).
inline constexpr std::size_t kMaxScenarioTraceRecords = 1'000'000;

struct ExpectationResult {
  int line = 0;
  std::string text;
  bool passed = false;
  std::string failure;  // why, when failed
};

struct ScenarioRun {
  std::vector<ExpectationResult> results;
  std::vector<TraceRecord> trace;
  int first_failure_record = -1;  // trace index near the first failure, -1 if none
  // Errors in the scenario itself (CheckScenario; the trace limit): the caller exits 2. When
  // set, `results` also holds one failed result per error.
  std::vector<std::string> errors;
  int passed() const;
  int failed() const;
};

using EngineMaker =
    std::function<std::unique_ptr<Engine>(const MissionModel&, BehaviourHost&, MissionClock&)>;

// Runs the steps on a fresh engine; never throws.
ScenarioRun RunScenario(const Scenario& scenario, const MissionModel& model,
                        const EngineMaker& make_engine);

// Every scenario of a file, each on a fresh engine, in file order.
std::vector<ScenarioRun> RunScenarioFile(const ScenarioFile& file, const MissionModel& model,
                                         const EngineMaker& make_engine);

// A JUnit XML report (`sortie test --format junit`): one testsuite per file, one testcase per
// scenario (named by `scenario NAME`, classname "MISSION [ENGINE]"), <failure> with the failed
// expectations and the trace around the first, <error> for CheckScenario errors.
std::string FormatJunit(const ScenarioFile& file, const std::vector<ScenarioRun>& runs,
                        const std::string& engine);

// One <testsuite> of a report of several (`sortie test --format junit` over many files and both
// engines): the runs of `file` on `engine`, named "FILE [ENGINE]".
struct JunitSuite {
  const ScenarioFile* file = nullptr;
  const std::vector<ScenarioRun>* runs = nullptr;
  std::string engine;
};
// One JUnit document: <testsuites> with totals over every suite, the suites in order.
std::string FormatJunit(const std::vector<JunitSuite>& suites);

// The trace from a few records before `at` to a few after, one FormatTraceRecord line each,
// marking `at` with ">>".
std::string TraceAround(const std::vector<TraceRecord>& trace, int at, int before = 4,
                        int after = 3);

}  // namespace sortie::dsl
