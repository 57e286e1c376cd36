// Events per second and ns per event of both engines on the shipped pick_place mission: the
// same seeded stream of events (valid arguments; guards pass 3 in 4 by a fixed pattern) drives
// the interpreter and the generated Boost.MSM machine, with no trace sink and with a counting
// sink (records built and delivered).
#include <benchmark/benchmark.h>

#include <random>

#include "app/behaviours/robot_vocabulary.h"
#include "app/trials/engine_registry.h"
#include "dsl/clock.h"
#include "dsl/interpreter.h"

namespace {

using namespace sortie;

class PatternHost final : public dsl::BehaviourHost {
 public:
  void RunAction(const dsl::BehaviourCall&, dsl::EventArguments) override {}
  bool EvaluateGuard(const dsl::BehaviourCall&, dsl::EventArguments) override {
    return (++calls_ & 3u) != 0;
  }
  bool PollInternalAction(const dsl::BehaviourCall&, double, std::vector<dsl::Value>&) override {
    return false;
  }

 private:
  unsigned calls_ = 0;
};

class CountingSink final : public dsl::TraceSink {
 public:
  void Record(const dsl::TraceRecord& record) override { count_ += record.sequence > 0; }
  std::uint64_t count_ = 0;
};

const dsl::MissionModel& PickPlace() {
  static const dsl::MissionModel model = [] {
    auto check = app::CheckMissionForRobot(
        std::string(SORTIE_SOURCE_DIR) + "/missions/pick_place.mission", "");
    if (!check.result.model) std::abort();
    return *check.result.model;
  }();
  return model;
}

struct Stream {
  std::vector<int> events;
  std::vector<std::vector<dsl::Value>> arguments;
};

const Stream& EventStream() {
  static const Stream stream = [] {
    const dsl::MissionModel& model = PickPlace();
    Stream s;
    std::mt19937_64 random(42);
    for (int i = 0; i < 4096; ++i) {
      const auto e = static_cast<std::size_t>(random() % model.events.size());
      std::vector<dsl::Value> args;
      for (const auto& p : model.events[e].parameters) {
        args.push_back(p.type == dsl::ValueType::kInteger ? dsl::Value::Integer(1)
                                                          : dsl::Value::Number(1.0, p.dimension));
      }
      s.events.push_back(static_cast<int>(e));
      s.arguments.push_back(std::move(args));
    }
    return s;
  }();
  return stream;
}

void RunEngine(benchmark::State& state, app::EngineKind kind, bool with_sink) {
  const dsl::MissionModel& model = PickPlace();
  const Stream& stream = EventStream();
  PatternHost host;
  dsl::ManualClock clock;
  CountingSink sink;
  std::string error;
  auto engine = app::MakeEngine(kind, model, host, clock, &error);
  if (!engine) {
    state.SkipWithError(error.c_str());
    return;
  }
  if (with_sink) engine->AddSink(sink);
  engine->Start();
  std::size_t i = 0;
  for (auto _ : state) {
    engine->Dispatch(stream.events[i], stream.arguments[i]);
    i = (i + 1) & 4095u;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  benchmark::DoNotOptimize(sink.count_);
}

void BM_InterpreterPickPlace(benchmark::State& s) {
  RunEngine(s, app::EngineKind::kInterpreter, false);
}
void BM_MsmPickPlace(benchmark::State& s) { RunEngine(s, app::EngineKind::kMsm, false); }
void BM_InterpreterPickPlaceTraced(benchmark::State& s) {
  RunEngine(s, app::EngineKind::kInterpreter, true);
}
void BM_MsmPickPlaceTraced(benchmark::State& s) { RunEngine(s, app::EngineKind::kMsm, true); }
BENCHMARK(BM_InterpreterPickPlace);
BENCHMARK(BM_MsmPickPlace);
BENCHMARK(BM_InterpreterPickPlaceTraced);
BENCHMARK(BM_MsmPickPlaceTraced);

}  // namespace
