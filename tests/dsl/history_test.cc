// Shallow history of composite states (docs/engine.md, "Shallow history"): the checker accepts
// `history` on a composite only, the interpreter resumes the last active sub-state (nested
// composites resume theirs or enter their initial sub-state), a row naming a sub-state ignores
// history, nothing but a new engine resets it, and the generated machine and the graph show it.
// Both engines run the same rules on missions/tests/history.mission in app_tests
// (tests/app/trials/history_engines_test.cc and the engine differential test).
#include <gtest/gtest.h>

#include "dsl/checker.h"
#include "dsl/clock.h"
#include "dsl/dot_export.h"
#include "dsl/interpreter.h"
#include "dsl/msm_generator.h"
#include "dsl/scenario_host.h"
#include "dsl/vector_trace_sink.h"
#include "tests/dsl/test_vocabulary.h"

namespace sortie::dsl {
namespace {

constexpr const char* kHistory = R"(mission history_test
robot test_bot
initial Idle
operator event Go
operator event Pause
operator event Resume
operator event Restart
operator abort event Abort
event Done
event Fail
event ScanOver
safe state Idle
state Paused
state Work {
  history
  initial Leg
  entry say("work")
  exit set_mode(mode: 0)
  timeout 100 s => Abort
  state Leg { entry start  exit stop }
  state Scan {
    history
    initial Wide
    timeout 40 s => ScanOver
    state Wide { entry turn(10 deg) }
    state Close { entry move(1 m) }
  }
  state Back {
    initial Up
    state Up
    state Down
  }
}
final state Finished success
Idle   --Go-->       Work
Leg    --Done-->     Scan
Wide   --Done-->     Close
Close  --Done-->     Wide
Scan   --ScanOver--> Back
Up     --Done-->     Down
Down   --Done-->     Finished
Work   --Pause-->    Paused
Paused --Resume-->   Work
Paused --Restart-->  Leg
Paused --Fail-->     Paused [ready] retry 1 then Work
Work   --Fail-->     Work
any    --Abort-->    Idle
)";

CheckResult Check(std::string_view text) {
  static const Vocabulary vocabulary = testing::TestVocabulary();
  return CheckMissionText(text, "history.mission", vocabulary, InMemoryImportResolver({}));
}

std::string All(const CheckResult& result) {
  std::string all;
  for (const Diagnostic& d : result.diagnostics) all += FormatDiagnostic(d);
  return all;
}

class HistoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    result_ = Check(kHistory);
    ASSERT_TRUE(result_.ok()) << All(result_);
    engine_ = std::make_unique<Interpreter>(*result_.model, host_, clock_);
    engine_->AddSink(sink_);
    engine_->Start();
  }
  const MissionModel& model() const { return *result_.model; }
  void Post(const std::string& event, double at) {
    clock_.Set(at);
    ASSERT_GE(model().FindEvent(event), 0) << event;
    engine_->Dispatch(model().FindEvent(event));
  }
  std::vector<std::string> Actions() const {
    std::vector<std::string> out;
    for (const auto& line : host_.log()) {
      if (line.rfind("action ", 0) == 0) out.push_back(line.substr(7));
    }
    return out;
  }
  std::string LastFired() const {
    for (auto it = sink_.records().rbegin(); it != sink_.records().rend(); ++it) {
      if (it->kind == TraceRecord::Kind::kFired || it->kind == TraceRecord::Kind::kRetryExhausted) {
        return it->from + " --" + it->event + "--> " + it->to;
      }
    }
    return "";
  }
  // Idle -> Leg -> Scan/Wide -> Close, at t = 1, 2, 3 s.
  void ToClose() {
    Post("Go", 1.0);
    Post("Done", 2.0);
    Post("Done", 3.0);
    ASSERT_EQ(engine_->state_name(), "Close");
  }

  CheckResult result_;
  ScriptedHost host_;
  ManualClock clock_;
  VectorTraceSink sink_;
  std::unique_ptr<Interpreter> engine_;
};

TEST_F(HistoryTest, TheCheckerMarksHistoryOnTheCompositesThatDeclareIt) {
  EXPECT_TRUE(model().states[model().FindState("Work")].history);
  EXPECT_TRUE(model().states[model().FindState("Scan")].history);
  EXPECT_FALSE(model().states[model().FindState("Back")].history);
  // The static target stays the initial leaf (lints, graphs); the engine decides at run time.
  const Transition& resume = model().transitions[8];
  ASSERT_EQ(model().events[resume.event].name, "Resume");
  EXPECT_EQ(resume.declared_target, model().FindState("Work"));
  EXPECT_EQ(resume.target, model().FindState("Leg"));
}

TEST_F(HistoryTest, TheFirstEntryEntersTheInitialSubState) {
  Post("Go", 1.0);
  EXPECT_EQ(engine_->state_name(), "Leg");
  EXPECT_EQ(engine_->EntryLeaf(model().FindState("Scan")), model().FindState("Wide"));
  EXPECT_EQ(engine_->EntryLeaf(model().FindState("Back")), model().FindState("Up"));
}

TEST_F(HistoryTest, ReEntryResumesTheLastSubStateAndANestedHistoryResumesItsOwn) {
  ToClose();
  Post("Pause", 4.0);
  EXPECT_EQ(engine_->state_name(), "Paused");
  host_.ClearLog();
  Post("Resume", 5.0);
  // Work's last sub-state was Scan; Scan's was Close. Entry outermost first, Scan has none.
  EXPECT_EQ(engine_->state_name(), "Close");
  EXPECT_EQ(LastFired(), "Paused --Resume--> Close");
  EXPECT_EQ(Actions(), (std::vector<std::string>{"say", "move"}));
}

TEST_F(HistoryTest, ANestedCompositeWithoutHistoryIsReEnteredAtItsInitialSubState) {
  ToClose();
  clock_.Set(43.0);
  engine_->Tick();  // Scan's timeout, 40 s after its entry at 2 s: ScanOver -> Back (Up)
  ASSERT_EQ(engine_->state_name(), "Up");
  Post("Done", 44.0);
  ASSERT_EQ(engine_->state_name(), "Down");
  Post("Pause", 45.0);
  Post("Resume", 46.0);
  EXPECT_EQ(engine_->state_name(), "Up");  // Work resumes Back, which has no history
}

TEST_F(HistoryTest, ARowNamingASubStateIgnoresHistoryAndBecomesTheNewHistory) {
  ToClose();
  Post("Pause", 4.0);
  Post("Restart", 5.0);
  EXPECT_EQ(engine_->state_name(), "Leg");
  Post("Pause", 6.0);
  Post("Resume", 7.0);
  EXPECT_EQ(engine_->state_name(), "Leg");
  // Scan keeps its own history while Work is elsewhere.
  Post("Done", 8.0);
  EXPECT_EQ(engine_->state_name(), "Close");
}

TEST_F(HistoryTest, AnAbortDoesNotResetHistory) {
  ToClose();
  Post("Abort", 4.0);
  EXPECT_EQ(engine_->state_name(), "Idle");
  Post("Go", 5.0);
  EXPECT_EQ(engine_->state_name(), "Close");
  EXPECT_EQ(LastFired(), "Idle --Go--> Close");
}

TEST_F(HistoryTest, ANewEngineStartsWithoutHistory) {
  ToClose();
  Post("Abort", 4.0);
  ScriptedHost host;
  ManualClock clock;
  Interpreter fresh(model(), host, clock);
  fresh.Start();
  fresh.Dispatch(model().FindEvent("Go"));
  EXPECT_EQ(fresh.state_name(), "Leg");
}

TEST_F(HistoryTest, AResumeIsAnEntryThatRestartsTheCompositesTimeouts) {
  ToClose();  // Work entered at 1 s, Scan at 2 s
  Post("Pause", 30.0);
  Post("Resume", 35.0);  // Work and Scan entered again at 35 s
  clock_.Set(74.9);
  engine_->Tick();  // 40 s after the first entry of Scan have long passed
  EXPECT_EQ(engine_->state_name(), "Close");
  clock_.Set(75.0);
  engine_->Tick();
  EXPECT_EQ(engine_->state_name(), "Up");
  bool scan_timeout = false;
  for (const auto& r : sink_.records()) {
    if (r.kind == TraceRecord::Kind::kTimeout) {
      scan_timeout = true;
      EXPECT_EQ(r.detail, "timeout 40 s of Scan");
      EXPECT_DOUBLE_EQ(r.time, 75.0);
    }
  }
  EXPECT_TRUE(scan_timeout);
}

TEST_F(HistoryTest, AFallbackToAHistoryCompositeResumesItToo) {
  ToClose();
  Post("Pause", 4.0);
  Post("Fail", 5.0);  // attempt 1 of 1: stays Paused
  EXPECT_EQ(engine_->state_name(), "Paused");
  Post("Fail", 6.0);  // spent: the fallback Work resumes Close
  EXPECT_EQ(engine_->state_name(), "Close");
  EXPECT_EQ(sink_.records().back().kind, TraceRecord::Kind::kRetryExhausted);
  EXPECT_EQ(LastFired(), "Paused --Fail--> Close");
}

TEST_F(HistoryTest, ARowFromAHistoryCompositeToItselfExitsAndResumesTheSameSubState) {
  ToClose();
  host_.ClearLog();
  Post("Fail", 4.0);  // Work --Fail--> Work
  EXPECT_EQ(engine_->state_name(), "Close");
  EXPECT_EQ(Actions(), (std::vector<std::string>{"set_mode", "say", "move"}));
}

TEST(HistoryChecker, HistoryOnAStateWithoutSubStatesIsE044AndTwiceIsE030) {
  const CheckResult leaf = Check(R"(mission h
robot test_bot
initial A
operator event Go
state A {
  history
}
A --Go--> A
)");
  EXPECT_FALSE(leaf.ok());
  ASSERT_FALSE(leaf.diagnostics.empty());
  EXPECT_EQ(leaf.diagnostics[0].code, "E044") << All(leaf);
  EXPECT_EQ(leaf.diagnostics[0].location.line, 6);
  EXPECT_NE(leaf.diagnostics[0].message.find("no sub-states"), std::string::npos) << All(leaf);

  const CheckResult twice = Check(R"(mission h
robot test_bot
initial A
operator event Go
state Air {
  initial A
  history
  history
  state A
}
A --Go--> A
)");
  EXPECT_FALSE(twice.ok());
  bool e030 = false;
  for (const Diagnostic& d : twice.diagnostics) e030 |= d.code == "E030" && d.location.line == 8;
  EXPECT_TRUE(e030) << All(twice);
}

TEST(HistoryGenerator, ARowIntoAHistoryCompositeBecomesOneMsmRowPerLeafItMayResume) {
  const CheckResult with = Check(kHistory);
  ASSERT_TRUE(with.ok()) << All(with);
  std::string text(kHistory);
  for (std::size_t at = text.find("  history\n"); at != std::string::npos;
       at = text.find("  history\n")) {
    text.erase(at, 10);
  }
  const CheckResult without = Check(text);
  ASSERT_TRUE(without.ok()) << All(without);
  // Paused --Resume--> Work may end in Leg, Wide, Close or Up (Back has no history: not Down).
  // Rows into Work: Idle --Go-->, Paused --Resume-->, the fallback of Paused --Fail-->, and
  // Work --Fail--> Work from each of Work's 5 leaves: 8 rows of 4 leaves instead of 1; and
  // Leg --Done--> Scan may resume Wide or Close: 2 instead of 1.
  EXPECT_EQ(MsmRowCount(*with.model), MsmRowCount(*without.model) + 8 * 3 + 1);
  const std::string header = GenerateMsmHeader(*with.model);
  const int resume = 8;
  const std::string r = std::to_string(resume);
  const auto index = [&](const char* state) {
    return std::to_string(with.model->FindState(state));
  };
  EXPECT_NE(header.find("FiresInto<Guard" + r + ", " + r + ", " + index("Leg") + ">"),
            std::string::npos);
  EXPECT_NE(header.find("AlsoInto<" + r + ", " + index("Close") + ">"), std::string::npos);
  EXPECT_EQ(header.find("AlsoInto<" + r + ", " + index("Down") + ">"), std::string::npos);
  EXPECT_NE(header.find("SpentInto<"), std::string::npos);
  // A mission without history generates none of it, and the fingerprints differ.
  EXPECT_EQ(GenerateMsmHeader(*without.model).find("FiresInto"), std::string::npos);
  EXPECT_NE(ModelFingerprint(*with.model), ModelFingerprint(*without.model));
}

TEST(HistoryGraph, AHistoryCompositeHasAnHNodeThatRowsEnterAndThatPointsAtTheInitialSubState) {
  static const Vocabulary vocabulary = testing::TestVocabulary();
  const CheckResult result = Check(kHistory);
  ASSERT_TRUE(result.ok()) << All(result);
  const std::string dot = MissionToDot(*result.model, vocabulary);
  const std::size_t cluster = dot.find("subgraph \"cluster_state_Work\" {");
  const std::size_t h = dot.find("\"__H_Work\" [shape=circle, label=\"H\"");
  ASSERT_NE(cluster, std::string::npos) << dot;
  ASSERT_NE(h, std::string::npos) << dot;
  EXPECT_GT(h, cluster);
  EXPECT_LT(h, dot.find("subgraph \"cluster_state_Scan\" {"));  // Work's own, not Scan's
  EXPECT_NE(dot.find("\"__H_Scan\" [shape=circle"), std::string::npos) << dot;
  EXPECT_EQ(dot.find("\"__H_Back\""), std::string::npos) << dot;
  EXPECT_NE(dot.find("\"Paused\" -> \"__H_Work\" [label=\"Resume"), std::string::npos) << dot;
  EXPECT_NE(dot.find("\"__H_Work\" -> \"Leg\" [style=dashed"), std::string::npos) << dot;
  EXPECT_NE(dot.find("\"__H_Scan\" -> \"Wide\" [style=dashed"), std::string::npos) << dot;
  // A row naming a sub-state still points at the sub-state.
  EXPECT_NE(dot.find("\"Paused\" -> \"Leg\" [label=\"Restart"), std::string::npos) << dot;
  // A composite without history keeps its cluster edge.
  EXPECT_NE(dot.find("lhead=\"cluster_state_Back\""), std::string::npos) << dot;
}

}  // namespace
}  // namespace sortie::dsl
