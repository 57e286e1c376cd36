#include "dsl/parser.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/dsl/test_vocabulary.h"

namespace sortie::dsl {
namespace {

ast::MissionFile ParseOk(std::string_view text) {
  Diagnostics diagnostics;
  ast::MissionFile file = ParseMission(text, "t.mission", diagnostics);
  for (const auto& d : diagnostics.all()) ADD_FAILURE() << FormatDiagnostic(d);
  return file;
}

TEST(Parser, CleanMissionHasEveryConstruct) {
  const ast::MissionFile file = ParseOk(testing::kCleanMission);
  ASSERT_TRUE(file.mission);
  EXPECT_EQ(file.mission->name->text, "clean");
  EXPECT_EQ(file.robot->name->text, "test_bot");
  EXPECT_EQ(file.world->value->text, "worlds/empty.toml");
  EXPECT_EQ(file.tick->value->number, 20.0);
  EXPECT_EQ(file.tick->value->unit, "Hz");
  EXPECT_EQ(file.initial->name->text, "Idle");
  ASSERT_EQ(file.events.size(), 6u);
  EXPECT_TRUE(file.events[0].operator_event);
  EXPECT_TRUE(file.events[1].abort_event);
  ASSERT_EQ(file.events[5].parameters.size(), 3u);
  EXPECT_EQ(file.events[5].parameters[2].type.text, "int");
  ASSERT_EQ(file.groups.size(), 1u);
  EXPECT_TRUE(file.groups[0].airborne);
  EXPECT_EQ(file.groups[0].members.size(), 2u);
  ASSERT_EQ(file.states.size(), 4u);
  EXPECT_TRUE(file.states[0].is_safe);
  EXPECT_TRUE(file.states[3].is_final);
  EXPECT_EQ(file.states[1].entry.size(), 2u);
  EXPECT_EQ(file.states[1].internal_actions.size(), 3u);
  ASSERT_EQ(file.states[1].timeouts.size(), 1u);
  EXPECT_EQ(file.states[1].timeouts[0].duration.unit, "min");
  ASSERT_EQ(file.transitions.size(), 7u);
}

TEST(Parser, TransitionPiecesAndPositions) {
  const ast::MissionFile file =
      ParseOk("A --Go--> B [ready && !x(1 m) || y] / a, b(speed: 2 m/s)\n  retry 3 then C\n");
  ASSERT_EQ(file.transitions.size(), 1u);
  const ast::Transition& row = file.transitions[0];
  EXPECT_EQ(row.source.text, "A");
  EXPECT_EQ(row.event.text, "Go");
  EXPECT_EQ(row.event.position.column, 5);
  EXPECT_EQ(row.target.text, "B");
  ASSERT_TRUE(row.guard);
  EXPECT_EQ(row.guard->text, "ready && !x(1 m) || y");
  ASSERT_EQ(row.guard->calls.size(), 3u);
  // ((ready && !x) || y): post-order ready, x, !, &&, y, ||
  ASSERT_EQ(row.guard->nodes.size(), 6u);
  EXPECT_EQ(row.guard->nodes.back().kind, ast::GuardNode::Kind::kOr);
  EXPECT_EQ(row.guard->nodes[3].kind, ast::GuardNode::Kind::kAnd);
  EXPECT_EQ(row.guard->nodes[2].kind, ast::GuardNode::Kind::kNot);
  ASSERT_EQ(row.actions.size(), 2u);
  EXPECT_EQ(row.actions[1].arguments[0].value.unit, "m/s");
  ASSERT_TRUE(row.retry);
  EXPECT_EQ(row.retry->count.integer, 3);
  EXPECT_EQ(row.retry->fallback.text, "C");
  EXPECT_EQ(row.retry->fallback.position.line, 2);
}

TEST(Parser, AnyAndGroupSourcesAndInternalTargets) {
  const ast::MissionFile file =
      ParseOk("any --A--> X\nany g --B--> internal / s\nrecovery S --C--> T\n");
  ASSERT_EQ(file.transitions.size(), 3u);
  EXPECT_EQ(file.transitions[0].source_kind, ast::Transition::SourceKind::kAny);
  EXPECT_EQ(file.transitions[1].source_kind, ast::Transition::SourceKind::kGroup);
  EXPECT_EQ(file.transitions[1].source.text, "g");
  EXPECT_TRUE(file.transitions[1].internal);
  EXPECT_TRUE(file.transitions[2].marked_recovery);
}

TEST(Parser, ExtendStateIsMarked) {
  const ast::MissionFile file = ParseOk("extend state A {\n  timeout 2 s => E\n}\n");
  ASSERT_EQ(file.states.size(), 1u);
  EXPECT_TRUE(file.states[0].is_extension);
}

TEST(Parser, RecoversAndReportsSeveralSyntaxErrors) {
  Diagnostics diagnostics;
  const ast::MissionFile file = ParseMission(
      "A --Go B\nstate S\nB --Go--> C D\nstate T {\n  wile x => E\n}\n", "t.mission", diagnostics);
  ASSERT_EQ(diagnostics.all().size(), 3u);
  EXPECT_EQ(diagnostics.all()[0].location.line, 1);
  EXPECT_EQ(diagnostics.all()[1].location.line, 3);
  EXPECT_EQ(diagnostics.all()[2].location.line, 5);
  for (const auto& d : diagnostics.all()) EXPECT_EQ(d.code, "E003");
  EXPECT_EQ(file.states.size(), 2u);  // S and T still parsed
}

TEST(Parser, DeepGuardNestingIsRefusedNotRecursedInto) {
  std::string text = "A --Go--> B [";
  for (int i = 0; i < 100000; ++i) text += '(';
  text += "ready]\n";
  Diagnostics diagnostics;
  ParseMission(text, "t.mission", diagnostics);
  ASSERT_GE(diagnostics.all().size(), 1u);
  EXPECT_EQ(diagnostics.all()[0].code, "E004");
}

TEST(Parser, LongFlatGuardIsRefusedBeyondTheNodeLimit) {
  std::string text = "A --Go--> B [ready";
  for (int i = 0; i < 10000; ++i) text += " || ready";
  text += "]\n";
  Diagnostics diagnostics;
  ParseMission(text, "t.mission", diagnostics);
  ASSERT_GE(diagnostics.all().size(), 1u);
  EXPECT_EQ(diagnostics.all()[0].code, "E004");
}

TEST(Parser, UnitsAreKnownWithTheirDimensionAndScale) {
  EXPECT_EQ(FindUnit("cm")->dimension, Dimension::kLength);
  EXPECT_DOUBLE_EQ(FindUnit("cm")->to_si, 0.01);
  EXPECT_DOUBLE_EQ(FindUnit("ms")->to_si, 0.001);
  EXPECT_DOUBLE_EQ(FindUnit("%")->to_si, 0.01);
  EXPECT_NEAR(FindUnit("deg")->to_si, M_PI / 180.0, 1e-15);
  EXPECT_EQ(FindUnit("Hz")->dimension, Dimension::kFrequency);
  EXPECT_EQ(FindUnit("m/s")->dimension, Dimension::kSpeed);
  EXPECT_EQ(FindUnit("kg"), nullptr);
}

}  // namespace
}  // namespace sortie::dsl
