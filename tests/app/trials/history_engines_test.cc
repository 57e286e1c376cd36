// Shallow history on both engines (docs/engine.md, "Shallow history"): the test mission
// missions/tests/history.mission, compiled into sortie, run on the interpreter and on its generated
// Boost.MSM machine, where the leaf a history target resumes is chosen at run time by the Engine
// (EngineHooks::TargetLeaf) and the generated rows follow it. The engine differential test also
// drives this mission with 10,000 random sequences.
#include <gtest/gtest.h>

#include "app/behaviours/robot_vocabulary.h"
#include "app/trials/engine_registry.h"
#include "dsl/clock.h"
#include "dsl/interpreter.h"
#include "dsl/scenario_host.h"
#include "dsl/vector_trace_sink.h"

namespace sortie::app {
namespace {

class HistoryOnBothEngines : public ::testing::TestWithParam<EngineKind> {
 protected:
  void SetUp() override {
    check_ = CheckMissionForRobot(
        std::string(SORTIE_SOURCE_DIR) + "/missions/tests/history.mission", "");
    ASSERT_TRUE(check_.result.model.has_value());
    std::string error;
    engine_ = MakeEngine(GetParam(), model(), host_, clock_, &error);
    ASSERT_NE(engine_, nullptr) << error;
    ASSERT_STREQ(engine_->kind(), EngineKindName(GetParam()));
    engine_->AddSink(sink_);
    engine_->Start();
  }
  const dsl::MissionModel& model() const { return *check_.result.model; }
  void Post(const char* event) { engine_->Dispatch(model().FindEvent(event)); }
  void Fire(const char* internal) {
    host_.SetInternal(internal, dsl::ScriptedHost::Firing::kOnce);
    clock_.Set(clock_.Now() + 0.02);
    engine_->Tick();
  }
  std::vector<std::string> Actions() const {
    std::vector<std::string> out;
    for (const auto& line : host_.log()) {
      if (line.rfind("action ", 0) == 0) out.push_back(line.substr(7));
    }
    return out;
  }
  // Landed -> Hovering -> Surveying (Outbound) -> Scanning (Wide) -> Close.
  void ToClose() {
    Post("Takeoff");
    Fire("altitude_above");
    Post("Survey");
    Fire("controller_converged");
    Fire("controller_converged");
    ASSERT_EQ(engine_->state_name(), "Close");
  }

  RobotMissionCheck check_;
  dsl::ScriptedHost host_;
  dsl::ManualClock clock_;
  dsl::VectorTraceSink sink_;
  std::unique_ptr<dsl::Engine> engine_;
};

TEST_P(HistoryOnBothEngines, AResumeEntersTheCompositesOutermostFirstDownToTheResumedLeaf) {
  ToClose();
  host_.ClearLog();
  Post("Pause");
  EXPECT_EQ(Actions(), (std::vector<std::string>{"hold_position", "abort_controllers"}));
  host_.ClearLog();
  Post("Resume");
  EXPECT_EQ(engine_->state_name(), "Close");
  EXPECT_EQ(sink_.records().back().to, "Close");
  // Surveying's entry, Scanning has none, then Close's: not Outbound's go_to, not Wide's.
  EXPECT_EQ(Actions(), (std::vector<std::string>{"store_home", "go_to_relative"}));
}

TEST_P(HistoryOnBothEngines, AFallbackIntoAHistoryCompositeResumesIt) {
  ToClose();
  Post("Pause");
  host_.SetGuard("battery_above", false);
  Post("Resume");
  Post("Resume");
  EXPECT_EQ(engine_->state_name(), "Paused");
  Post("Resume");
  EXPECT_EQ(engine_->state_name(), "Close");
  EXPECT_EQ(sink_.records().back().kind, dsl::TraceRecord::Kind::kRetryExhausted);
}

TEST_P(HistoryOnBothEngines, ANestedCompositeWithoutHistoryAndANamedSubStateUseNoHistory) {
  ToClose();
  Fire("controller_converged");  // Close --Next--> Wide (attempt 1 of 3)
  clock_.Set(clock_.Now() + 41.0);
  engine_->Tick();  // Scanning's timeout: ScanDone -> Return, at Climb
  ASSERT_EQ(engine_->state_name(), "Climb");
  Fire("controller_converged");
  ASSERT_EQ(engine_->state_name(), "Descend");
  Post("Pause");
  Post("Resume");
  EXPECT_EQ(engine_->state_name(), "Climb");  // Surveying resumes Return; Return has no history
  Post("Pause");
  Post("Restart");
  EXPECT_EQ(engine_->state_name(), "Outbound");
  Post("Abort");
  Post("Survey");
  EXPECT_EQ(engine_->state_name(), "Outbound");  // the history Restart left, kept by the abort
}

INSTANTIATE_TEST_SUITE_P(Engines, HistoryOnBothEngines,
                         ::testing::Values(EngineKind::kInterpreter, EngineKind::kMsm),
                         [](const ::testing::TestParamInfo<EngineKind>& param_info) {
                           return std::string(EngineKindName(param_info.param));
                         });

}  // namespace
}  // namespace sortie::app
