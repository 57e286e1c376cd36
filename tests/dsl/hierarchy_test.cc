// Composite states in the language: checking, the flattened dispatch table (inner rows first,
// then outer, then group and `any` rows), lints over leaves, the DOT clusters, and one run on the
// interpreter of a checked hierarchical mission (the engine rules are in engine_semantics.h,
// which both engines run).
#include <gtest/gtest.h>

#include "dsl/checker.h"
#include "dsl/clock.h"
#include "dsl/dot_export.h"
#include "dsl/interpreter.h"
#include "dsl/scenario_host.h"
#include "dsl/vector_trace_sink.h"
#include "tests/dsl/test_vocabulary.h"

namespace sortie::dsl {
namespace {

constexpr const char* kHierarchy = R"(mission hierarchy
robot test_bot
initial Idle
operator event Go
operator abort event Abort
event Done
event Low
airborne group flying = Air
safe state Idle
state Air {
  initial Working
  entry start
  exit stop
  while level_below(20 %) => Low
  timeout 10 min => Abort
  state Working { while done => Done }
  state Backing { while done => Done }
}
final state Finished success
Idle --Go--> Air
Working --Done--> Backing
Backing --Done--> Finished
Air --Low--> Idle / say("low")
Air --Go--> internal / turn(90 deg)
Working --Go--> Working [ready]
any flying --Abort--> Idle
)";

CheckResult Check(std::string_view text) {
  static const Vocabulary vocabulary = testing::TestVocabulary();
  return CheckMissionText(text, "h.mission", vocabulary, InMemoryImportResolver({}));
}

std::string All(const CheckResult& result) {
  std::string all;
  for (const Diagnostic& d : result.diagnostics) all += FormatDiagnostic(d);
  return all;
}

TEST(Hierarchy, CompositesResolveToLeavesAndDispatchTriesInnerRowsFirst) {
  const CheckResult result = Check(kHierarchy);
  ASSERT_TRUE(result.ok()) << All(result);
  EXPECT_EQ(result.diagnostics.size(), 0u) << All(result);
  const MissionModel& m = *result.model;
  const int air = m.FindState("Air"), working = m.FindState("Working");
  const int backing = m.FindState("Backing");
  EXPECT_EQ(m.states[air].children, (std::vector<int>{working, backing}));
  EXPECT_EQ(m.states[air].initial_child, working);
  EXPECT_EQ(m.states[working].parent, air);
  EXPECT_EQ(m.transitions[0].declared_target, air);
  EXPECT_EQ(m.transitions[0].target, working);  // entering Air enters its initial sub-state
  // Go in Working: Working's own row, then Air's internal row.
  EXPECT_EQ(m.dispatch[working][m.FindEvent("Go")], (std::vector<int>{5, 4}));
  EXPECT_EQ(m.dispatch[backing][m.FindEvent("Go")], (std::vector<int>{4}));
  // A group naming a composite means its leaves.
  EXPECT_EQ(m.groups[0].states, (std::vector<int>{working, backing}));
  EXPECT_EQ(m.dispatch[backing][m.FindEvent("Abort")], (std::vector<int>{6}));
  EXPECT_TRUE(m.dispatch[air][m.FindEvent("Abort")].empty());  // never active itself
}

TEST(Hierarchy, ACheckedHierarchicalMissionRunsWithCompositeMonitorsAndExitOrder) {
  const CheckResult result = Check(kHierarchy);
  ASSERT_TRUE(result.ok()) << All(result);
  const MissionModel& m = *result.model;
  ScriptedHost host;
  ManualClock clock;
  VectorTraceSink sink;
  Interpreter engine(m, host, clock);
  engine.AddSink(sink);
  engine.Start();
  engine.Dispatch(m.FindEvent("Go"));
  EXPECT_EQ(engine.state_name(), "Working");
  host.SetInternal("done", ScriptedHost::Firing::kOnce);
  clock.Set(1.0);
  engine.Tick();
  EXPECT_EQ(engine.state_name(), "Backing");
  host.ClearLog();
  host.SetInternal("level_below", ScriptedHost::Firing::kOnce);
  clock.Set(2.0);
  engine.Tick();  // Air's monitor, from a sub-state: exit Backing (none), exit Air, then the row
  EXPECT_EQ(engine.state_name(), "Idle");
  std::vector<std::string> actions;
  for (const auto& line : host.log()) {
    if (line.rfind("action ", 0) == 0) actions.push_back(line.substr(7));
  }
  EXPECT_EQ(actions, (std::vector<std::string>{"stop", "say"}));
}

TEST(Hierarchy, CompositeErrorsAreReported) {
  const CheckResult result = Check(R"(mission h
robot test_bot
initial A
operator event Go
final state Air {
  initial Nope
  history
  state A
}
A --Go--> A
)");
  EXPECT_FALSE(result.ok());
  int e044 = 0;
  for (const Diagnostic& d : result.diagnostics) e044 += d.code == "E044" ? 1 : 0;
  EXPECT_EQ(e044, 2) << All(result);  // final composite, Nope not a sub-state (history is fine)
}

TEST(Hierarchy, GraphDrawsCompositesAsClustersWithEdgesToTheCluster) {
  static const Vocabulary vocabulary = testing::TestVocabulary();
  const CheckResult result = Check(kHierarchy);
  ASSERT_TRUE(result.ok());
  const std::string dot = MissionToDot(*result.model, vocabulary);
  EXPECT_NE(dot.find("compound=true"), std::string::npos);
  EXPECT_NE(dot.find("subgraph \"cluster_state_Air\" {"), std::string::npos) << dot;
  EXPECT_NE(dot.find("lhead=\"cluster_state_Air\""), std::string::npos) << dot;
  EXPECT_NE(dot.find("ltail=\"cluster_state_Air\""), std::string::npos) << dot;
  const std::size_t cluster = dot.find("subgraph \"cluster_state_Air\"");
  const std::size_t working = dot.find("\"Working\" [label=");
  ASSERT_NE(working, std::string::npos);
  EXPECT_GT(working, cluster);
}

}  // namespace
}  // namespace sortie::dsl
