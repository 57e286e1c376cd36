// Every file in tests/dsl/corpus/ is a malformed (or lint-worthy) mission whose first line says
// which diagnostic it must produce and where: `# expect: E012 4:7`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "dsl/checker.h"
#include "tests/dsl/test_vocabulary.h"

namespace sortie::dsl {
namespace {

struct Expectation {
  std::string code;
  int line = 0;
  int column = 0;
};

std::optional<Expectation> ReadExpectation(const std::string& text) {
  std::istringstream stream(text.substr(0, text.find('\n')));
  std::string hash, expect, position;
  Expectation e;
  if (!(stream >> hash >> expect >> e.code >> position) || expect != "expect:") return {};
  if (std::sscanf(position.c_str(), "%d:%d", &e.line, &e.column) != 2) return {};
  return e;
}

TEST(Corpus, EveryMalformedMissionReportsItsCodeAtItsPosition) {
  const std::filesystem::path directory =
      std::filesystem::path(SORTIE_SOURCE_DIR) / "tests" / "dsl" / "corpus";
  const Vocabulary vocabulary = testing::TestVocabulary();
  std::set<std::string> codes;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    if (entry.path().extension() != ".mission") continue;
    ++files;
    std::ifstream stream(entry.path(), std::ios::binary);
    std::ostringstream text;
    text << stream.rdbuf();
    const auto expected = ReadExpectation(text.str());
    ASSERT_TRUE(expected) << entry.path() << ": missing `# expect: CODE LINE:COLUMN`";
    codes.insert(expected->code);
    const CheckResult result = CheckMissionFile(entry.path().string(), vocabulary);
    std::string all;
    bool found = false;
    for (const Diagnostic& d : result.diagnostics) {
      all += FormatDiagnostic(d);
      if (d.code == expected->code && d.location.line == expected->line &&
          d.location.column == expected->column) {
        found = true;
      }
    }
    EXPECT_TRUE(found) << entry.path().filename() << ": expected " << expected->code << " at "
                       << expected->line << ":" << expected->column << ", got:\n"
                       << all;
    EXPECT_EQ(result.ok(), expected->code[0] == 'W') << entry.path().filename() << "\n" << all;
  }
  EXPECT_GE(files, 30);
  EXPECT_GE(codes.size(), 30u);
}

}  // namespace
}  // namespace sortie::dsl
