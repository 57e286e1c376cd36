// A fixture that runs the engine-semantics suite (engine_semantics.h) on any engine: the
// interpreter in dsl_tests, the generated Boost.MSM machines in app_tests.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "dsl/clock.h"
#include "dsl/interpreter.h"
#include "dsl/scenario_host.h"
#include "dsl/vector_trace_sink.h"
#include "tests/dsl/sample_missions.h"

namespace sortie::dsl::testing {

using EngineFactory = std::unique_ptr<Engine> (*)(const MissionModel&, BehaviourHost&,
                                                  MissionClock&);

inline std::unique_ptr<Engine> MakeInterpreter(const MissionModel& model, BehaviourHost& host,
                                               MissionClock& clock) {
  return std::make_unique<Interpreter>(model, host, clock);
}

class EngineTest : public ::testing::TestWithParam<EngineFactory> {
 protected:
  Engine& Make(MissionModel model) {
    model_ = std::move(model);
    engine_ = GetParam()(model_, host_, clock_);
    engine_->AddSink(sink_);
    return *engine_;
  }
  Engine& Run(MissionModel model) {
    Make(std::move(model)).Start();
    return *engine_;
  }
  int EventIndex(const std::string& name) const { return model_.FindEvent(name); }
  void Dispatch(const std::string& event, std::vector<Value> arguments = {}) {
    ASSERT_GE(EventIndex(event), 0) << event;
    engine_->Dispatch(EventIndex(event), arguments);
  }
  // Advances the clock to `seconds` and ticks once.
  void TickAt(double seconds) {
    clock_.Set(seconds);
    engine_->Tick();
  }
  const TraceRecord& Last() const { return sink_.records().back(); }
  std::vector<TraceRecord> RecordsOf(TraceRecord::Kind kind) const {
    std::vector<TraceRecord> out;
    for (const auto& r : sink_.records()) {
      if (r.kind == kind) out.push_back(r);
    }
    return out;
  }
  // "from --event--> to" of every fired record.
  std::vector<std::string> Fired() const {
    std::vector<std::string> out;
    for (const auto& r : RecordsOf(TraceRecord::Kind::kFired)) {
      out.push_back(r.from + " --" + r.event + "--> " + r.to);
    }
    return out;
  }
  std::vector<std::string> Actions() const {
    std::vector<std::string> out;
    for (const auto& line : host_.log()) {
      if (line.rfind("action ", 0) == 0) out.push_back(line.substr(7));
    }
    return out;
  }
  // Drives pick_place from Landed to Pick.
  void FlyToPick() {
    Dispatch("Takeoff");
    Dispatch("Completed");
    host_.SetGuard("tracking_valid", true);
    Dispatch("ObjectId", {Value::Integer(4)});
    Dispatch("Completed");
    ASSERT_EQ(engine_->state_name(), "Pick");
  }

  MissionModel model_;
  ScriptedHost host_;
  ManualClock clock_;
  VectorTraceSink sink_;
  std::unique_ptr<Engine> engine_;
};

}  // namespace sortie::dsl::testing
