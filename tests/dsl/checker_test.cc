#include "dsl/checker.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/dsl/test_vocabulary.h"

namespace sortie::dsl {
namespace {

using testing::kCleanMission;
using testing::TestVocabulary;

CheckResult Check(std::string_view text, std::vector<ImportedFile> imports = {}) {
  static const Vocabulary vocabulary = TestVocabulary();
  return CheckMissionText(text, "m.mission", vocabulary,
                          InMemoryImportResolver(std::move(imports)));
}

std::vector<std::string> Codes(const CheckResult& result) {
  std::vector<std::string> codes;
  for (const Diagnostic& d : result.diagnostics) codes.push_back(d.code);
  return codes;
}

TEST(Checker, CleanMissionGivesAModelAndNoDiagnostics) {
  const CheckResult result = Check(kCleanMission);
  for (const auto& d : result.diagnostics) ADD_FAILURE() << FormatDiagnostic(d);
  ASSERT_TRUE(result.ok());
  const MissionModel& m = *result.model;
  EXPECT_EQ(m.name, "clean");
  EXPECT_EQ(m.robot, "test_bot");
  EXPECT_EQ(m.world, "worlds/empty.toml");
  EXPECT_DOUBLE_EQ(m.tick_hz, 20.0);
  EXPECT_EQ(m.initial_state, m.FindState("Idle"));
  EXPECT_EQ(m.states.size(), 4u);
  EXPECT_EQ(m.events.size(), 6u);
  EXPECT_EQ(m.transitions.size(), 7u);
  EXPECT_EQ(m.source_files, std::vector<std::string>{"m.mission"});
  EXPECT_EQ(m.source_text, kCleanMission);
}

TEST(Checker, QuantitiesAreNormalisedToSiAndDefaultsFilledInSignatureOrder) {
  const MissionModel m = *Check(kCleanMission).model;
  const Transition& go = m.transitions[0];
  ASSERT_EQ(go.actions.size(), 1u);
  ASSERT_EQ(go.actions[0].arguments.size(), 2u);
  EXPECT_EQ(go.actions[0].arguments[0], Value::Number(2.0, Dimension::kLength));
  EXPECT_EQ(go.actions[0].arguments[1], Value::Number(0.5, Dimension::kSpeed));
  EXPECT_EQ(go.actions[0].location.line, 33);
  EXPECT_EQ(go.actions[0].location.column, 82);
  const State& working = m.states[m.FindState("Working")];
  ASSERT_EQ(working.entry.size(), 2u);
  EXPECT_EQ(working.entry[0].arguments[0], Value::String("working"));
  const std::vector<Value> mode = {Value::Integer(2), Value::Boolean(true), Value::Number(1.0)};
  EXPECT_EQ(working.entry[1].arguments, mode);
  ASSERT_TRUE(working.timeout);
  EXPECT_DOUBLE_EQ(working.timeout->seconds, 90.0);
  EXPECT_EQ(working.timeout->event, m.FindEvent("Abort"));
  EXPECT_DOUBLE_EQ(m.states[m.FindState("Backing")].timeout->seconds, 0.5);
  EXPECT_DOUBLE_EQ(working.internal_actions[0].call.arguments[0].number, 0.10);
  EXPECT_EQ(working.internal_actions[0].call.arguments[0].dimension, Dimension::kRatio);
  const Transition& failed = m.transitions[2];
  EXPECT_NEAR(failed.actions[0].arguments[0].number, M_PI / 2.0, 1e-12);
}

TEST(Checker, GuardsKeepTheirTreeAndText) {
  const MissionModel m = *Check(kCleanMission).model;
  const Guard& guard = *m.transitions[0].guard;
  EXPECT_EQ(guard.text, "ready && !level_above(90 %) || close_to(20 cm)");
  ASSERT_EQ(guard.calls.size(), 3u);
  EXPECT_DOUBLE_EQ(guard.calls[1].arguments[0].number, 0.9);
  EXPECT_DOUBLE_EQ(guard.calls[2].arguments[0].number, 0.2);
  ASSERT_EQ(guard.nodes.size(), 6u);
  EXPECT_EQ(guard.nodes.back().kind, GuardNode::Kind::kOr);
  EXPECT_EQ(guard.nodes[guard.nodes.back().left].kind, GuardNode::Kind::kAnd);
}

TEST(Checker, DispatchListsSpecificRowsThenGroupAndAnyRowsInFileOrder) {
  const MissionModel m = *Check(kCleanMission).model;
  const int working = m.FindState("Working");
  const int idle = m.FindState("Idle");
  const int abort = m.FindEvent("Abort");
  const int low = m.FindEvent("Low");
  EXPECT_EQ(m.dispatch[working][abort], std::vector<int>{5});
  EXPECT_EQ(m.dispatch[working][low], std::vector<int>{6});
  EXPECT_TRUE(m.dispatch[idle][abort].empty());  // Idle is not in group busy
  EXPECT_EQ(m.dispatch[idle][m.FindEvent("Go")], std::vector<int>{0});
  EXPECT_EQ(m.transitions[5].source_kind, Transition::SourceKind::kGroup);
  EXPECT_EQ(m.transitions[6].source_kind, Transition::SourceKind::kAny);
}

TEST(Checker, InternalRowsRetriesGroupsAndMarkersAreResolved) {
  const MissionModel m = *Check(kCleanMission).model;
  const Transition& internal = m.transitions[3];
  EXPECT_TRUE(internal.internal);
  EXPECT_EQ(internal.target, internal.source);
  const Transition& failed = m.transitions[2];
  ASSERT_TRUE(failed.retry);
  EXPECT_EQ(failed.retry->max_attempts, 2);
  EXPECT_EQ(failed.retry->fallback_state, m.FindState("Idle"));
  EXPECT_TRUE(failed.recovery);
  EXPECT_FALSE(m.transitions[0].recovery);
  ASSERT_EQ(m.groups.size(), 1u);
  EXPECT_TRUE(m.groups[0].airborne);
  EXPECT_EQ(m.groups[0].states, (std::vector<int>{m.FindState("Working"), m.FindState("Backing")}));
  EXPECT_EQ(m.states[m.FindState("Working")].groups, std::vector<int>{0});
  EXPECT_TRUE(m.states[m.FindState("Idle")].is_safe);
  EXPECT_TRUE(m.states[m.FindState("Finished")].is_final);
  EXPECT_TRUE(m.events[m.FindEvent("Abort")].abort_event);
  EXPECT_TRUE(m.events[m.FindEvent("Go")].operator_event);
  const Event& position = m.events[m.FindEvent("Position")];
  ASSERT_EQ(position.parameters.size(), 3u);
  EXPECT_EQ(position.parameters[1].dimension, Dimension::kAngle);
  EXPECT_EQ(position.parameters[2].type, ValueType::kInteger);
}

constexpr const char* kBase = R"(mission base
robot test_bot
initial A
operator event Go
event Done
state A
state B {
  while done => Done
}
A --Go--> B
B --Done--> A
)";

TEST(Checker, ImportsMergeDeclarationsAndExtensionsAddToImportedStates) {
  const CheckResult result = Check(R"(mission top
import "base.mission"
event Late
extend state B {
  entry start
  timeout 3 s => Late
}
B --Late--> A / stop
)",
                                   {{"base.mission", kBase}});
  for (const auto& d : result.diagnostics) ADD_FAILURE() << FormatDiagnostic(d);
  ASSERT_TRUE(result.ok());
  const MissionModel& m = *result.model;
  EXPECT_EQ(m.name, "top");
  EXPECT_EQ(m.robot, "test_bot");  // inherited from the import
  EXPECT_EQ(m.initial_state, m.FindState("A"));
  EXPECT_EQ(m.source_files, (std::vector<std::string>{"m.mission", "base.mission"}));
  ASSERT_EQ(m.transitions.size(), 3u);
  EXPECT_EQ(m.transitions[0].location.file, "base.mission");
  EXPECT_EQ(m.transitions[2].location.file, "m.mission");
  const State& b = m.states[m.FindState("B")];
  EXPECT_EQ(b.entry.size(), 1u);
  ASSERT_TRUE(b.timeout);
  EXPECT_DOUBLE_EQ(b.timeout->seconds, 3.0);
  EXPECT_EQ(b.location.file, "base.mission");
}

TEST(Checker, ImportCycleAcrossTwoFilesIsReported) {
  const CheckResult result =
      Check("mission top\nimport \"a.mission\"\n",
            {{"a.mission", "import \"b.mission\"\n"}, {"b.mission", "import \"a.mission\"\n"}});
  EXPECT_FALSE(result.ok());
  const auto codes = Codes(result);
  ASSERT_NE(std::find(codes.begin(), codes.end(), "E029"), codes.end());
  const auto it = std::find_if(result.diagnostics.begin(), result.diagnostics.end(),
                               [](const Diagnostic& d) { return d.code == "E029"; });
  EXPECT_EQ(it->location.file, "b.mission");
  EXPECT_NE(it->message.find("a.mission -> b.mission -> a.mission"), std::string::npos);
}

TEST(Checker, ReportsSeveralErrorsInOneRun) {
  const CheckResult result = Check(R"(mission many
initial A
operator event Go
state A
state B
A --Go--> Bee
A --Goo--> B
B --Go--> A / strat
B --Go--> A [level_above(30)]
)");
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(Codes(result), (std::vector<std::string>{"E010", "E011", "E012", "E023"}));
  EXPECT_EQ(result.ErrorCount(), 4);
}

TEST(Checker, UnknownNamesGetADidYouMeanHint) {
  const CheckResult result = Check(R"(mission hint
initial A
operator event Go
state A
A --Go--> A [ready] / strat
)");
  ASSERT_EQ(result.diagnostics.size(), 1u);
  EXPECT_EQ(result.diagnostics[0].hint, "did you mean 'start'?");
  EXPECT_EQ(FormatDiagnostic(result.diagnostics[0]),
            "m.mission:5:23: error[E012]: unknown action 'strat'\n"
            "  5 | A --Go--> A [ready] / strat\n"
            "    |                       ^~~~~\n"
            "  hint: did you mean 'start'?\n");
}

TEST(Checker, AStringParameterWithChoicesAcceptsOnlyThem) {
  Vocabulary vocabulary = TestVocabulary();
  Parameter gear{"gear", ValueType::kString, Dimension::kNone, std::nullopt, {"low", "high"}};
  vocabulary.Add({"use_gear", BehaviourKind::kAction, {gear}, "select a gear", false});
  const auto check = [&](std::string_view text) {
    return CheckMissionText(text, "m.mission", vocabulary, InMemoryImportResolver({}));
  };
  const CheckResult good = check(R"(mission gears
initial A
operator event Go
state A { entry use_gear("high") }
final state B
A --Go--> B / use_gear(gear: "low")
)");
  for (const auto& d : good.diagnostics) ADD_FAILURE() << FormatDiagnostic(d);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(good.model->states[0].entry[0].arguments[0], Value::String("high"));

  const CheckResult bad = check(R"(mission gears
initial A
operator event Go
state A { entry use_gear("reverse") }
final state B
A --Go--> B
)");
  ASSERT_EQ(bad.diagnostics.size(), 1u);
  EXPECT_EQ(FormatDiagnostic(bad.diagnostics[0]),
            "m.mission:4:26: error[E031]: parameter 'gear' of 'use_gear' cannot be \"reverse\"\n"
            "  4 | state A { entry use_gear(\"reverse\") }\n"
            "    |                          ^~~~~~~~~\n"
            "  hint: expected one of \"low\", \"high\"\n");
}

TEST(Checker, WarningsAloneStillGiveAModel) {
  const CheckResult result = Check(R"(mission warn
initial A
operator event Go
operator event Spare
state A
state B
A --Go--> B
B --Go--> A
)");
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(Codes(result), std::vector<std::string>{"W006"});
  EXPECT_EQ(result.WarningCount(), 1);
  EXPECT_EQ(result.ErrorCount(), 0);
}

TEST(Checker, GroupInternalRowsHaveNoTarget) {
  const CheckResult result = Check(R"(mission g
initial A
operator event Go
operator event Ping
group all = A, B
state A
state B
A --Go--> B
B --Go--> A
any all --Ping--> internal / stop
)");
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(result.model->transitions[2].internal);
  EXPECT_EQ(result.model->transitions[2].target, -1);
}

TEST(Checker, EmptyInputReportsTheMissingDeclarations) {
  const CheckResult result = Check("");
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(Codes(result), (std::vector<std::string>{"E006", "E006"}));
}

TEST(Checker, HugeInputIsRefused) {
  const std::string huge(kMaxMissionFileBytes + 1, ' ');
  const CheckResult result = Check(huge);
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(Codes(result), std::vector<std::string>{"E005"});
}

TEST(Checker, DeclaredRobotIsReadWithoutAVocabulary) {
  EXPECT_EQ(DeclaredRobot("mission x\nrobot uav_arm\n"), "uav_arm");
  EXPECT_EQ(DeclaredRobot("mission x\n"), std::nullopt);
}

TEST(Checker, UnreadableFileIsFlagged) {
  const Vocabulary vocabulary = TestVocabulary();
  const CheckResult result = CheckMissionFile("/nonexistent/dir/x.mission", vocabulary);
  EXPECT_TRUE(result.input_unreadable);
  ASSERT_EQ(result.diagnostics.size(), 1u);
  EXPECT_EQ(result.diagnostics[0].code, "E000");
}

TEST(Diagnostics, JsonEscapesControlsAndReplacesInvalidUtf8) {
  EXPECT_EQ(JsonQuote("a\"b\\c\n\x01\xff\xc3\xa9"), "\"a\\\"b\\\\c\\n\\u0001\\ufffd\xc3\xa9\"");
  Diagnostic d;
  d.code = "W001";
  d.severity = Severity::kWarning;
  d.location = {"f.mission", 3, 7};
  d.length = 2;
  d.message = "m";
  EXPECT_EQ(DiagnosticToJson(d),
            "{\"file\":\"f.mission\",\"line\":3,\"column\":7,\"length\":2,\"severity\":"
            "\"warning\",\"code\":\"W001\",\"message\":\"m\",\"hint\":\"\"}");
}

}  // namespace
}  // namespace sortie::dsl
