#include "dsl/interpreter.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/dsl/engine_semantics.h"

namespace sortie::dsl::testing {
namespace {

INSTANTIATE_TEST_SUITE_P(Interpreter, EngineTest, ::testing::Values(&MakeInterpreter));

TEST(Interpreter, KindIsInterp) {
  MissionModel model = UavBasicModel();
  ScriptedHost host;
  ManualClock clock;
  Interpreter interpreter(model, host, clock);
  EXPECT_STREQ(interpreter.kind(), "interp");
}

TEST(Interpreter, FollowsTheDispatchTableOrderNotTheRowOrder) {
  MissionModel model = PickPlaceModel();
  const int hovering = model.FindState("Hovering");
  const int object_id = model.FindEvent("ObjectId");
  auto& rows =
      model.dispatch[static_cast<std::size_t>(hovering)][static_cast<std::size_t>(object_id)];
  ASSERT_EQ(rows.size(), 2u);
  std::swap(rows[0], rows[1]);  // object_known's row is now tried first
  ScriptedHost host;
  ManualClock clock;
  VectorTraceSink sink;
  Interpreter interpreter(model, host, clock);
  interpreter.AddSink(sink);
  interpreter.Start();
  interpreter.Dispatch(model.FindEvent("Takeoff"));
  interpreter.Dispatch(model.FindEvent("Completed"));
  const std::vector<Value> id = {Value::Integer(1)};
  interpreter.Dispatch(object_id, id);
  EXPECT_EQ(interpreter.state_name(), "ReachingGoal");
}

TEST(CheckEventArguments, AcceptsAnIntegerForAPlainNumberParameter) {
  ModelBuilder b("m");
  b.Event("Speed", {Parameter{"factor", ValueType::kNumber, Dimension::kNone, std::nullopt, {}}});
  b.State("A");
  const MissionModel model = b.Build();
  const std::vector<Value> integer = {Value::Integer(2)};
  EXPECT_EQ(CheckEventArguments(model, 0, integer), "");
  const std::vector<Value> text = {Value::String("fast")};
  EXPECT_EQ(CheckEventArguments(model, 0, text),
            "Speed argument 'factor' must be a number, got a string");
}

}  // namespace
}  // namespace sortie::dsl::testing

namespace sortie::dsl::testing {
namespace {

// Run under ThreadSanitizer (-DSORTIE_TSAN=ON): producers post while the engine drains and ticks.
TEST(InterpreterThreads, ConcurrentPostingLosesNothingAndKeepsEachProducersOrder) {
  const MissionModel model = PickPlaceModel();
  ScriptedHost host;
  ManualClock clock;
  VectorTraceSink sink;
  Interpreter engine(model, host, clock);
  engine.AddSink(sink);
  engine.Start();
  engine.Dispatch(model.FindEvent("Takeoff"));
  engine.Dispatch(model.FindEvent("Completed"));
  ASSERT_EQ(engine.state_name(), "Hovering");
  constexpr int kProducers = 4;
  constexpr int kPerProducer = 2000;
  const int hold = model.FindEvent("Hold");  // internal row in Hovering: the state stays
  std::atomic<int> finished_producers{0};
  std::vector<std::thread> producers;
  for (int p = 0; p < kProducers; ++p) {
    producers.emplace_back([&, p] {
      for (int i = 0; i < kPerProducer; ++i) {
        if (i % 2 == 0) {
          engine.Post(hold);
        } else {
          engine.PostByName(p == 0 ? "NoSuchEvent" : "Hold");
        }
      }
      finished_producers.fetch_add(1);
    });
  }
  while (finished_producers.load() < kProducers) {
    clock.Advance(0.001);
    engine.Tick();
    (void)engine.state();  // readable from any thread
  }
  for (auto& t : producers) t.join();
  engine.Drain();
  int fired = 0, refused = 0;
  for (const auto& r : sink.records()) {
    if (r.kind == TraceRecord::Kind::kFired && r.event == "Hold") ++fired;
    if (r.kind == TraceRecord::Kind::kOperatorRefused) ++refused;
  }
  EXPECT_EQ(refused, kPerProducer / 2);
  EXPECT_EQ(fired, kProducers * kPerProducer - refused);
  EXPECT_EQ(engine.state_name(), "Hovering");
  for (std::size_t i = 0; i < sink.records().size(); ++i) {
    EXPECT_EQ(sink.records()[i].sequence, i);
  }
}

}  // namespace
}  // namespace sortie::dsl::testing
