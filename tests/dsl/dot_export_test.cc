#include "dsl/dot_export.h"

#include <gtest/gtest.h>

#include "dsl/checker.h"
#include "tests/dsl/test_vocabulary.h"

namespace sortie::dsl {
namespace {

std::string Dot() {
  static const Vocabulary vocabulary = testing::TestVocabulary();
  const CheckResult result =
      CheckMissionText(testing::kCleanMission, "c.mission", vocabulary, InMemoryImportResolver({}));
  EXPECT_TRUE(result.ok());
  return MissionToDot(*result.model, vocabulary);
}

bool Contains(const std::string& text, const std::string& piece) {
  return text.find(piece) != std::string::npos;
}

TEST(DotExport, GroupsAreClustersAndStatesListTheirBehaviours) {
  const std::string dot = Dot();
  EXPECT_TRUE(Contains(dot, "digraph \"clean\" {"));
  EXPECT_TRUE(Contains(dot, "subgraph \"cluster_busy\""));
  EXPECT_TRUE(Contains(dot, "label=\"airborne group busy\""));
  EXPECT_TRUE(Contains(dot, "while level_below(level: 10 %) => Low\\l"));
  EXPECT_TRUE(Contains(dot, "timeout 90 s => Abort\\l"));
  EXPECT_TRUE(Contains(dot, "\"Finished\" [label=\"Finished\\l\", peripheries=2]"));
  EXPECT_TRUE(Contains(dot, "__start -> \"Idle\""));
}

TEST(DotExport, EdgesShowEventGuardAndActionsWithColoursForOperatorAndRecovery) {
  const std::string dot = Dot();
  // Operator event: green; default speed is not drawn, the given one is.
  EXPECT_TRUE(Contains(dot,
                       "\"Idle\" -> \"Working\" [label=\"Go [ready && !level_above(90 %) || "
                       "close_to(20 cm)] / move(distance: 2 m, speed: 0.5 m/s)\\l\", "
                       "color=\"#2ca02c\""));
  // Retry row: red, with its bound, and a dotted fallback edge.
  EXPECT_TRUE(Contains(dot,
                       "\"Working\" -> \"Backing\" [label=\"Failed / turn(angle: 1.5708 "
                       "rad)\\lretry 2\\l\", color=\"#d62728\""));
  EXPECT_TRUE(Contains(dot, "\"Working\" -> \"Idle\" [label=\"Failed after 2 retries\\l\""));
  // Internal row: dashed self loop; group and any sources as pseudo-nodes.
  EXPECT_TRUE(Contains(dot, "\"Working\" -> \"Working\" [label=\"internal: Position / stop\\l\""));
  EXPECT_TRUE(Contains(dot, "\"__any busy\" -> \"Idle\""));
  EXPECT_TRUE(Contains(dot, "\"__any\" -> \"Idle\""));
}

TEST(DotExport, ValuesAreFormattedInSiUnits) {
  EXPECT_EQ(FormatValue(Value::Number(0.3, Dimension::kRatio)), "30 %");
  EXPECT_EQ(FormatValue(Value::Number(0.05, Dimension::kLength)), "0.05 m");
  EXPECT_EQ(FormatValue(Value::Integer(7)), "7");
  EXPECT_EQ(FormatValue(Value::Boolean(true)), "true");
  EXPECT_EQ(FormatValue(Value::String("x")), "\"x\"");
}

}  // namespace
}  // namespace sortie::dsl
