// libFuzzer harness over the lexer, parser, checker and DOT export: any bytes must give a
// consistent result (a model exactly when there are no errors) without crashing, hanging or
// tripping ASan/UBSan. Imports resolve against a fixed in-memory file so they are exercised too.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "dsl/checker.h"
#include "dsl/dot_export.h"

namespace {

sortie::dsl::Vocabulary MakeVocabulary() {
  using namespace sortie::dsl;
  Vocabulary v;
  const auto length =
      Parameter{"distance", ValueType::kNumber, Dimension::kLength, std::nullopt, {}};
  const auto speed = Parameter{
      "speed", ValueType::kNumber, Dimension::kSpeed, Value::Number(1.0, Dimension::kSpeed), {}};
  const auto ratio = Parameter{"level", ValueType::kNumber, Dimension::kRatio, std::nullopt, {}};
  const auto time = Parameter{
      "for", ValueType::kNumber, Dimension::kTime, Value::Number(1.0, Dimension::kTime), {}};
  const auto id = Parameter{"id", ValueType::kInteger, Dimension::kNone, std::nullopt, {}};
  v.Add({"start", BehaviourKind::kAction, {}, "", true});
  v.Add({"stop", BehaviourKind::kAction, {}, "", false});
  v.Add({"move", BehaviourKind::kAction, {length, speed}, "", true});
  v.Add({"set", BehaviourKind::kAction, {id}, "", false});
  v.Add({"ready", BehaviourKind::kGuard, {}, "", false});
  v.Add({"level_above", BehaviourKind::kGuard, {ratio}, "", false});
  v.Add({"done", BehaviourKind::kInternalAction, {}, "", false});
  v.Add({"elapsed", BehaviourKind::kInternalAction, {time}, "", false});
  return v;
}

const char* kShared = R"(mission shared
robot fuzz
initial A
operator event Go
abort event Abort
event Done
safe state A
state B {
  while done => Done
  timeout 2 s => Abort
}
A --Go--> B [ready] / move(1 m)
B --Done--> A
B --Abort--> A
)";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const sortie::dsl::Vocabulary vocabulary = MakeVocabulary();
  static const sortie::dsl::ImportResolver resolver =
      sortie::dsl::InMemoryImportResolver({{"shared.mission", kShared}});
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const sortie::dsl::CheckResult result =
      sortie::dsl::CheckMissionText(text, "fuzz.mission", vocabulary, resolver);
  if (result.ok() != (result.ErrorCount() == 0)) std::abort();
  for (const auto& diagnostic : result.diagnostics) {
    if (sortie::dsl::FormatDiagnostic(diagnostic).empty()) std::abort();
    if (sortie::dsl::DiagnosticToJson(diagnostic).empty()) std::abort();
  }
  if (result.model) {
    const std::string dot = sortie::dsl::MissionToDot(*result.model, vocabulary);
    if (dot.empty()) std::abort();
  }
  return 0;
}
