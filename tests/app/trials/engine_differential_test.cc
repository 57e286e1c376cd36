// The two engines have one meaning: for every shipped mission (and the history test mission,
// missions/tests/history.mission), both engines are driven with the same seeded random sequences
// of events, guard outcomes, internal-action firings and clock advances, and must produce
// identical traces, record for record.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <sstream>

#include "app/behaviours/robot_vocabulary.h"
#include "app/trials/engine_registry.h"
#include "dsl/clock.h"
#include "dsl/interpreter.h"
#include "dsl/text_trace_sink.h"
#include "dsl/vector_trace_sink.h"

namespace sortie::app {
namespace {

// Guards and internal actions answer from a seeded generator; actions do nothing.
class RandomHost final : public dsl::BehaviourHost {
 public:
  RandomHost(const dsl::MissionModel& model, std::uint64_t seed) : model_(model), random_(seed) {}
  void RunAction(const dsl::BehaviourCall&, dsl::EventArguments) override {}
  bool EvaluateGuard(const dsl::BehaviourCall&, dsl::EventArguments) override {
    return (random_() & 3u) != 0;  // passes 3 times in 4
  }
  bool PollInternalAction(const dsl::BehaviourCall&, double,
                          std::vector<dsl::Value>& arguments) override {
    if (random_() % 8u != 0) return false;
    arguments.clear();
    (void)model_;
    return true;  // events with parameters get none: the engines must reject them alike
  }
  std::mt19937_64& random() { return random_; }

 private:
  const dsl::MissionModel& model_;
  std::mt19937_64 random_;
};

std::vector<dsl::Value> ArgumentsFor(const dsl::Event& event, std::mt19937_64& random) {
  std::vector<dsl::Value> arguments;
  for (const dsl::Parameter& parameter : event.parameters) {
    switch (parameter.type) {
      case dsl::ValueType::kInteger:
        arguments.push_back(dsl::Value::Integer(static_cast<std::int64_t>(random() % 10)));
        break;
      case dsl::ValueType::kBoolean:
        arguments.push_back(dsl::Value::Boolean(random() & 1u));
        break;
      case dsl::ValueType::kString:
        arguments.push_back(dsl::Value::String("s"));
        break;
      case dsl::ValueType::kNumber:
        arguments.push_back(
            dsl::Value::Number(static_cast<double>(random() % 100) / 10.0, parameter.dimension));
        break;
    }
  }
  if (!arguments.empty() && random() % 10 == 0) arguments.pop_back();  // a malformed one
  return arguments;
}

std::vector<dsl::TraceRecord> RunSequence(dsl::Engine& engine, RandomHost& host,
                                          dsl::ManualClock& clock, dsl::VectorTraceSink& sink,
                                          std::uint64_t seed) {
  std::mt19937_64 driver(seed ^ 0x9e3779b97f4a7c15ull);
  const dsl::MissionModel& model = engine.model();
  engine.AddSink(sink);
  engine.Start();
  const int steps = 20 + static_cast<int>(driver() % 40);
  for (int step = 0; step < steps && !engine.finished(); ++step) {
    const unsigned choice = static_cast<unsigned>(driver() % 10);
    if (choice < 6) {
      const auto e = static_cast<std::size_t>(driver() % model.events.size());
      engine.Dispatch(static_cast<int>(e), ArgumentsFor(model.events[e], driver));
    } else if (choice < 9) {
      clock.Advance(static_cast<double>(driver() % 400) / 10.0);  // up to 40 s: timeouts fire
      engine.Tick();
    } else {
      engine.PostByName(driver() & 1u ? "NoSuchEvent" : model.events[0].name);
      engine.Drain();
    }
  }
  (void)host;
  return sink.records();
}

std::string Around(const std::vector<dsl::TraceRecord>& trace, std::size_t at) {
  std::ostringstream out;
  const std::size_t begin = at > 3 ? at - 3 : 0;
  for (std::size_t i = begin; i < std::min(trace.size(), at + 3); ++i) {
    out << (i == at ? " >> " : "    ") << dsl::FormatTraceRecord(trace[i]) << "\n";
  }
  return out.str();
}

class EngineDifferential : public ::testing::TestWithParam<const char*> {};

TEST_P(EngineDifferential, BothEnginesGiveIdenticalTracesOnTenThousandRandomSequences) {
  const std::string path = std::string(SORTIE_SOURCE_DIR) + "/missions/" + GetParam() + ".mission";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not shipped";
  const auto check = CheckMissionForRobot(path, "");
  ASSERT_TRUE(check.result.model.has_value()) << path << " does not check";
  const dsl::MissionModel& model = *check.result.model;
  std::string error;
  ASSERT_NE(FindCompiledMachine(model, &error), nullptr) << error;
  constexpr int kSequences = 10000;
  std::size_t records = 0;
  // Rows that entered another leaf than their static target (the initial leaf): shallow history.
  std::size_t resumed = 0;
  const bool has_history = std::any_of(model.states.begin(), model.states.end(),
                                       [](const dsl::State& s) { return s.history; });
  for (int sequence = 0; sequence < kSequences; ++sequence) {
    const std::uint64_t seed = 0x5eed0000ull + static_cast<std::uint64_t>(sequence);
    RandomHost interp_host(model, seed), msm_host(model, seed);
    dsl::ManualClock interp_clock, msm_clock;
    dsl::VectorTraceSink interp_sink, msm_sink;
    auto interp = MakeEngine(EngineKind::kInterpreter, model, interp_host, interp_clock, &error);
    auto msm = MakeEngine(EngineKind::kMsm, model, msm_host, msm_clock, &error);
    ASSERT_NE(msm, nullptr) << error;
    const auto a = RunSequence(*interp, interp_host, interp_clock, interp_sink, seed);
    const auto b = RunSequence(*msm, msm_host, msm_clock, msm_sink, seed);
    records += a.size();
    for (const dsl::TraceRecord& r : a) {
      if (r.transition < 0) continue;
      const dsl::Transition& t = model.transitions[static_cast<std::size_t>(r.transition)];
      int fixed = -1;
      if (r.kind == dsl::TraceRecord::Kind::kFired && !t.internal) fixed = t.target;
      if (r.kind == dsl::TraceRecord::Kind::kRetryExhausted) fixed = t.retry->fallback_state;
      if (fixed >= 0 && r.to != model.states[static_cast<std::size_t>(fixed)].name) ++resumed;
    }
    if (a != b) {
      std::size_t at = 0;
      while (at < a.size() && at < b.size() && a[at] == b[at]) ++at;
      FAIL() << GetParam() << ": sequence " << sequence << " (seed " << seed
             << ") diverges at record " << at << "\ninterp:\n"
             << Around(a, at) << "msm:\n"
             << Around(b, at);
    }
  }
  EXPECT_GT(records, static_cast<std::size_t>(kSequences) * 10);
  if (has_history) {
    EXPECT_GT(resumed, static_cast<std::size_t>(kSequences) / 20) << "history barely exercised";
  } else {
    EXPECT_EQ(resumed, 0u);
  }
  RecordProperty("records", static_cast<int>(records));
  RecordProperty("history_resumes", static_cast<int>(resumed));
}

INSTANTIATE_TEST_SUITE_P(ShippedMissions, EngineDifferential,
                         ::testing::Values("uav_basic", "pick_place", "visual_servo",
                                           "tests/history"));  // shallow history (issue 15)

}  // namespace
}  // namespace sortie::app
