// Bad bytes of every kind give diagnostics, never a crash, a hang or a stack overflow.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "dsl/checker.h"
#include "tests/dsl/test_vocabulary.h"

namespace sortie::dsl {
namespace {

using namespace std::string_literals;

CheckResult Check(std::string_view text) {
  static const Vocabulary vocabulary = testing::TestVocabulary();
  return CheckMissionText(text, "r.mission", vocabulary, InMemoryImportResolver({}));
}

// The invariant every result keeps: a model exactly when there are no errors, and every
// diagnostic located inside the input.
void ExpectConsistent(const CheckResult& result, std::string_view text) {
  EXPECT_EQ(result.ok(), result.ErrorCount() == 0);
  const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  for (const Diagnostic& d : result.diagnostics) {
    EXPECT_LE(d.location.line, lines) << d.code;
    EXPECT_FALSE(d.code.empty());
    EXPECT_FALSE(FormatDiagnostic(d).empty());
  }
}

TEST(CheckerRobustness, EveryTruncationOfACleanMissionIsDiagnosedOrClean) {
  const std::string text = testing::kCleanMission;
  int clean = 0;
  for (std::size_t length = 0; length <= text.size(); ++length) {
    const CheckResult result = Check(std::string_view(text).substr(0, length));
    ExpectConsistent(result, std::string_view(text).substr(0, length));
    if (result.ok()) ++clean;
  }
  EXPECT_GE(clean, 1);  // at least the whole text
  EXPECT_TRUE(Check(text).ok());
}

TEST(CheckerRobustness, SeededRandomBytesGiveErrorsNotCrashes) {
  std::mt19937 generator(20180601);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int round = 0; round < 200; ++round) {
    std::string junk(static_cast<std::size_t>(1 + round * 37 % 4000), '\0');
    for (char& c : junk) c = static_cast<char>(byte(generator));
    const CheckResult result = Check(junk);
    ExpectConsistent(result, junk);
    EXPECT_FALSE(result.ok());
  }
}

TEST(CheckerRobustness, SeededTokenSoupFromTheLanguageNeverCrashes) {
  const std::vector<std::string> pieces = {
      "mission",  "state",   "event", "group",  "any",      "--",     "-->",      "=>",
      "{",        "}",       "[",     "]",      "(",        ")",      "&&",       "||",
      "!",        "/",       ",",     ":",      "=",        "A",      "B",        "Go",
      "ready",    "move",    "1 m",   "2 s",    "30 %",     "\n",     "\"s\"",    "retry",
      "then",     "timeout", "while", "entry",  "internal", "extend", "operator", "abort",
      "airborne", "safe",    "final", "import", "initial",  "#c\n",   "-1e309"};
  std::mt19937 generator(42);
  std::uniform_int_distribution<std::size_t> pick(0, pieces.size() - 1);
  for (int round = 0; round < 300; ++round) {
    std::string soup;
    for (int i = 0; i < 200; ++i) soup += pieces[pick(generator)] + " ";
    ExpectConsistent(Check(soup), soup);
  }
}

TEST(CheckerRobustness, DeeplyNestedNotChainIsBounded) {
  std::string text = "mission n\ninitial A\noperator event Go\nstate A\nA --Go--> A [";
  text += std::string(1'000'000, '!');
  text += "ready]\n";
  const CheckResult result = Check(text);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.diagnostics[0].code, "E004");
}

TEST(CheckerRobustness, ManyUnclosedBracesAndParensAreDiagnosed) {
  const std::string text =
      "mission n\nstate A {" + std::string(100000, '{') + std::string(100000, '(') + "\n";
  const CheckResult result = Check(text);
  ExpectConsistent(result, text);
  EXPECT_FALSE(result.ok());
}

TEST(CheckerRobustness, NulBytesAndCarriageReturnsAreHandled) {
  // 32 bytes, the NUL included; the length comes from the literal, not from a count by hand
  // (a hand count of 34 read past the 33-byte array).
  const std::string text = "mission n\r\ninitial A\r\nstate A\0\r\n"s;
  const CheckResult result = Check(text);
  ExpectConsistent(result, text);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.diagnostics[0].code, "E001");
}

TEST(CheckerRobustness, ManyStatesAndRowsScaleLinearlyEnoughToFinish) {
  std::string text = "mission big\ninitial S0\noperator event Go\n";
  for (int i = 0; i < 3000; ++i) text += "state S" + std::to_string(i) + "\n";
  for (int i = 0; i < 3000; ++i) {
    text += "S" + std::to_string(i) + " --Go--> S" + std::to_string((i + 1) % 3000) + "\n";
  }
  const CheckResult result = Check(text);
  EXPECT_TRUE(result.ok());
  EXPECT_EQ(result.model->states.size(), 3000u);
}

}  // namespace
}  // namespace sortie::dsl
