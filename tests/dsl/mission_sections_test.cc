// Outcomes, `success when`, the `operator { }` section, parameters with per-run overrides and
// lists (docs/language.md, "Outcomes", "The unattended operator", "Parameters").
#include <gtest/gtest.h>

#include <numbers>

#include "dsl/checker.h"
#include "dsl/event_script.h"
#include "tests/dsl/test_vocabulary.h"

namespace sortie::dsl {
namespace {

using testing::TestVocabulary;

Vocabulary VocabularyWithRoute() {
  Vocabulary v = TestVocabulary();
  Parameter route;
  route.name = "route";
  route.list = true;
  route.fields = {Parameter{"x", ValueType::kNumber, Dimension::kLength, std::nullopt, {}},
                  Parameter{"yaw", ValueType::kNumber, Dimension::kAngle, std::nullopt, {}}};
  v.Add({"follow", BehaviourKind::kAction, {route}, "follow a route", true});
  return v;
}

CheckResult Check(std::string_view text, CheckOptions options = {}) {
  static const Vocabulary vocabulary = VocabularyWithRoute();
  return CheckMissionText(text, "m.mission", vocabulary, InMemoryImportResolver({}), options);
}

std::string All(const CheckResult& result) {
  std::string all;
  for (const Diagnostic& d : result.diagnostics) all += FormatDiagnostic(d);
  return all;
}

bool Has(const CheckResult& result, const std::string& code, int line) {
  for (const Diagnostic& d : result.diagnostics) {
    if (d.code == code && d.location.line == line) return true;
  }
  return false;
}

constexpr const char* kOutcomes = R"(mission outcomes
robot test_bot
initial A
operator event Go
operator event Quit
state A
final state Delivered success
final state Aborted failure operator_abort "Operator aborted"
A --Go--> Delivered
A --Quit--> Aborted
success when ready && !level_above(90 %)
)";

TEST(Outcomes, FinalStatesCarryTheirOutcomeAndSuccessConditionsAreGuards) {
  const CheckResult result = Check(kOutcomes);
  ASSERT_TRUE(result.ok()) << All(result);
  const MissionModel& m = *result.model;
  const State& delivered = m.states[m.FindState("Delivered")];
  EXPECT_EQ(delivered.outcome.kind, Outcome::Kind::kSuccess);
  EXPECT_EQ(delivered.outcome.location.line, 7);
  const State& aborted = m.states[m.FindState("Aborted")];
  EXPECT_EQ(aborted.outcome.kind, Outcome::Kind::kFailure);
  EXPECT_EQ(aborted.outcome.failure_mode, "operator_abort");
  EXPECT_EQ(aborted.outcome.description, "Operator aborted");
  EXPECT_EQ(m.states[m.FindState("A")].outcome.kind, Outcome::Kind::kNone);
  ASSERT_EQ(m.success_conditions.size(), 1u);
  EXPECT_EQ(m.success_conditions[0].text, "ready && !level_above(90 %)");
  ASSERT_EQ(m.success_conditions[0].calls.size(), 2u);
  EXPECT_DOUBLE_EQ(m.success_conditions[0].calls[1].arguments[0].number, 0.9);
}

TEST(Outcomes, OutcomeOnANonFinalStateAndABadSuccessGuardAreErrors) {
  const CheckResult result = Check(R"(mission o
robot test_bot
initial A
operator event Go
state A success
final state B failure Bad-Mode
A --Go--> B
success when stop
)");
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(Has(result, "E040", 5)) << All(result);
  EXPECT_TRUE(Has(result, "E003", 6)) << All(result);  // `Bad-Mode` is not one identifier
  EXPECT_TRUE(Has(result, "E013", 8)) << All(result);  // an action used as a success condition
}

constexpr const char* kOperator = R"(mission op
robot test_bot
initial Landed
operator event Takeoff
operator event StartPicking
operator event Goto(x: m, yaw: rad)
event Done
state Landed
state Hovering { while done => Done }
final state End success
Landed --Takeoff--> Hovering
Hovering --StartPicking--> End
Hovering --Goto--> internal
Hovering --Done--> End
operator {
  at 0.5 s Takeoff            # comments are allowed
  once on enter Hovering StartPicking
  on enter Hovering after 2 s Goto(x: 1 m, yaw: 90 deg)
}
)";

TEST(OperatorSection, LinesAreStoredAsAnEventScriptThatParses) {
  const CheckResult result = Check(kOperator);
  ASSERT_TRUE(result.ok()) << All(result);
  const MissionModel& m = *result.model;
  EXPECT_TRUE(m.operator_declared);
  EXPECT_EQ(m.operator_location.line, 15);
  std::string error;
  const auto script = ParseEventScript(m.operator_script, "operator", &error);
  ASSERT_TRUE(script) << error;
  ASSERT_EQ(script->entries.size(), 3u);
  EXPECT_DOUBLE_EQ(script->entries[0].time, 0.5);
  EXPECT_EQ(script->entries[0].call.name, "Takeoff");
  EXPECT_TRUE(script->entries[1].once);
  EXPECT_EQ(script->entries[1].state, "Hovering");
  EXPECT_DOUBLE_EQ(script->entries[2].delay, 2.0);
  EXPECT_TRUE(CheckEventScript(m, *script).empty());
}

TEST(OperatorSection, NoSectionMeansNoOperator) {
  const CheckResult result = Check(kOutcomes);
  ASSERT_TRUE(result.ok());
  EXPECT_FALSE(result.model->operator_declared);
  EXPECT_TRUE(result.model->operator_script.empty());
}

TEST(OperatorSection, BadLinesAreErrorsAtTheirLocation) {
  std::string text = kOperator;
  text.replace(text.find("operator {"), std::string::npos, R"(operator {
  at 1 s Takeof
  on enter Hover StartPicking
  at 2 s Done
  at 1e999 s Takeoff
  on enter Hovering after -1 s Takeoff
  at 3 s Goto(x: 1 s, yaw: 0 deg)
}
operator {
}
)");
  const CheckResult result = Check(text);
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(Has(result, "E011", 16)) << All(result);
  EXPECT_TRUE(Has(result, "E010", 17)) << All(result);
  EXPECT_TRUE(Has(result, "E042", 18)) << All(result);
  EXPECT_TRUE(Has(result, "E043", 19)) << All(result);
  EXPECT_TRUE(Has(result, "E043", 20)) << All(result);
  EXPECT_TRUE(Has(result, "E043", 21)) << All(result);
  EXPECT_TRUE(Has(result, "E030", 23)) << All(result);
  for (const Diagnostic& d : result.diagnostics) {
    if (d.code == "E010") {
      EXPECT_EQ(d.location.column, 12) << FormatDiagnostic(d);
    }
  }
}

constexpr const char* kParams = R"(mission params
robot test_bot
initial A
param approach = 2.1 m
param hover = 1.5 s
param fast = 50 cm/s
param label = "near"
param route = [(1 m, 0 deg), (2 m, 90 deg), (3 m, 180 deg)]
operator event Go
state A
state B { timeout hover => Go }
final state C success
A --Go--> B / move(approach, speed: fast), say(label)
B --Go--> C / follow(route)
)";

TEST(Parameters, AreUsableWhereverALiteralIsAndRecordedInTheModel) {
  const CheckResult result = Check(kParams);
  ASSERT_TRUE(result.ok()) << All(result);
  const MissionModel& m = *result.model;
  ASSERT_EQ(m.parameters.size(), 5u);
  EXPECT_EQ(m.parameters[0].name, "approach");
  EXPECT_EQ(m.parameters[0].value, Value::Number(2.1, Dimension::kLength));
  EXPECT_EQ(m.parameters[0].text, "2.1 m");
  EXPECT_FALSE(m.parameters[0].overridden);
  const Transition& go = m.transitions[0];
  EXPECT_EQ(go.actions[0].arguments[0], Value::Number(2.1, Dimension::kLength));
  EXPECT_EQ(go.actions[0].arguments[1], Value::Number(0.5, Dimension::kSpeed));
  EXPECT_EQ(go.actions[1].arguments[0], Value::String("near"));
  EXPECT_DOUBLE_EQ(m.states[m.FindState("B")].timeout->seconds, 1.5);
  const Value& route = m.transitions[1].actions[0].arguments[0];
  ASSERT_EQ(route.shape, Value::Shape::kList);
  ASSERT_EQ(route.items.size(), 3u);
  EXPECT_EQ(route.items[1].shape, Value::Shape::kTuple);
  EXPECT_EQ(route.items[1].items[0], Value::Number(2.0, Dimension::kLength));
  EXPECT_NEAR(route.items[2].items[1].number, std::numbers::pi, 1e-12);
}

TEST(Parameters, OverridesReplaceValuesAndAreRecorded) {
  const CheckResult result =
      Check(kParams, {{"approach=1.9m", "hover = 250 ms", "route=[(5 m, 0 rad)]"}});
  ASSERT_TRUE(result.ok()) << All(result);
  const MissionModel& m = *result.model;
  EXPECT_EQ(m.parameters[0].value, Value::Number(1.9, Dimension::kLength));
  EXPECT_TRUE(m.parameters[0].overridden);
  EXPECT_EQ(m.parameters[0].text, "1.9m");
  EXPECT_EQ(m.transitions[0].actions[0].arguments[0], Value::Number(1.9, Dimension::kLength));
  EXPECT_DOUBLE_EQ(m.states[m.FindState("B")].timeout->seconds, 0.25);
  EXPECT_EQ(m.transitions[1].actions[0].arguments[0].items.size(), 1u);
  EXPECT_FALSE(m.parameters[2].overridden);
}

TEST(Parameters, BadOverridesAreErrorsNamingTheOverride) {
  for (const auto& [text, code] :
       std::vector<std::pair<std::string, std::string>>{{"aproach=1.9m", "E051"},
                                                        {"approach=1.9s", "E052"},
                                                        {"approach=\"x\"", "E052"},
                                                        {"route=1 m", "E052"},
                                                        {"approach", "E053"},
                                                        {"approach=1.9 furlong", "E053"}}) {
    const CheckResult result = Check(kParams, {{text}});
    EXPECT_FALSE(result.ok()) << text;
    ASSERT_FALSE(result.diagnostics.empty()) << text;
    EXPECT_EQ(result.diagnostics[0].code, code) << text << "\n" << All(result);
    EXPECT_EQ(result.diagnostics[0].location.file, "--set");
  }
  const CheckResult misspelt = Check(kParams, {{"aproach=1.9m"}});
  EXPECT_EQ(misspelt.diagnostics[0].hint, "did you mean 'approach'?");
}

TEST(Parameters, WrongUnitAtTheUseSiteIsAnErrorThere) {
  const CheckResult result = Check(R"(mission p
robot test_bot
initial A
param wait = 2 s
operator event Go
state A
final state B success
A --Go--> B / move(wait)
)");
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(Has(result, "E022", 8)) << All(result);
}

TEST(Parameters, AListParameterNeedsTuplesOfItsFields) {
  const CheckResult result = Check(R"(mission p
robot test_bot
initial A
param route = [1 m, 2 m]
operator event Go
state A
final state B success
A --Go--> B / follow(route)
A --Go--> B [ready] / follow(2 m)
)");
  EXPECT_FALSE(result.ok());
  EXPECT_TRUE(Has(result, "E054", 8)) << All(result);
  EXPECT_TRUE(Has(result, "E054", 9)) << All(result);
}

}  // namespace
}  // namespace sortie::dsl
