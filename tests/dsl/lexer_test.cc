#include "dsl/lexer.h"

#include <gtest/gtest.h>

namespace sortie::dsl {
namespace {

std::vector<Token> LexOk(std::string_view text) {
  Diagnostics diagnostics;
  auto tokens = Lex(text, "t.mission", diagnostics);
  EXPECT_EQ(diagnostics.error_count(), 0) << text;
  return tokens;
}

TEST(Lexer, TransitionArrowsAreThreeTokensAroundTheEventName) {
  const auto tokens = LexOk("A --Go--> B");
  ASSERT_EQ(tokens.size(), 6u);
  EXPECT_EQ(tokens[0].kind, TokenKind::kIdentifier);
  EXPECT_EQ(tokens[1].kind, TokenKind::kArrowTail);
  EXPECT_EQ(tokens[2].text, "Go");
  EXPECT_EQ(tokens[3].kind, TokenKind::kArrowHead);
  EXPECT_EQ(tokens[4].text, "B");
  EXPECT_EQ(tokens[4].column, 11);
  EXPECT_EQ(tokens[5].kind, TokenKind::kEnd);
}

TEST(Lexer, NegativeNumbersKeepTheirSignAndIntegersAreMarked) {
  const auto tokens = LexOk("move(-1.5 m, 3, 1e-3)");
  EXPECT_EQ(tokens[2].kind, TokenKind::kNumber);
  EXPECT_EQ(tokens[2].text, "-1.5");
  EXPECT_FALSE(tokens[2].is_integer);
  EXPECT_EQ(tokens[5].text, "3");
  EXPECT_TRUE(tokens[5].is_integer);
  EXPECT_EQ(tokens[7].text, "1e-3");
  EXPECT_FALSE(tokens[7].is_integer);
}

TEST(Lexer, CommentsAreSkippedAndLinesCounted) {
  const auto tokens = LexOk("# héllo\n  state A # trailing\nstate B");
  ASSERT_EQ(tokens.size(), 5u);
  EXPECT_EQ(tokens[0].line, 2);
  EXPECT_EQ(tokens[0].column, 3);
  EXPECT_TRUE(tokens[0].first_on_line);
  EXPECT_FALSE(tokens[1].first_on_line);
  EXPECT_EQ(tokens[2].line, 3);
  EXPECT_TRUE(tokens[2].first_on_line);
}

TEST(Lexer, OperatorsAndPunctuation) {
  const auto tokens = LexOk("[!a && b || c] / x => E { } ( ) , : = %");
  const std::vector<TokenKind> expected = {
      TokenKind::kLeftBracket, TokenKind::kBang,         TokenKind::kIdentifier,
      TokenKind::kAndAnd,      TokenKind::kIdentifier,   TokenKind::kOrOr,
      TokenKind::kIdentifier,  TokenKind::kRightBracket, TokenKind::kSlash,
      TokenKind::kIdentifier,  TokenKind::kFatArrow,     TokenKind::kIdentifier,
      TokenKind::kLeftBrace,   TokenKind::kRightBrace,   TokenKind::kLeftParen,
      TokenKind::kRightParen,  TokenKind::kComma,        TokenKind::kColon,
      TokenKind::kEquals,      TokenKind::kPercent,      TokenKind::kEnd};
  ASSERT_EQ(tokens.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(tokens[i].kind, expected[i]) << i;
}

TEST(Lexer, StringsKeepEscapedQuotes) {
  const auto tokens = LexOk(R"(world "a \"b\" c")");
  EXPECT_EQ(tokens[1].kind, TokenKind::kString);
  EXPECT_EQ(tokens[1].text, R"("a \"b\" c")");
}

TEST(Lexer, UnexpectedCharacterIsReportedWithItsColumnAndSkipped) {
  Diagnostics diagnostics;
  const auto tokens = Lex("state A $ state B", "t.mission", diagnostics);
  ASSERT_EQ(diagnostics.all().size(), 1u);
  EXPECT_EQ(diagnostics.all()[0].code, "E001");
  EXPECT_EQ(diagnostics.all()[0].location.column, 9);
  EXPECT_EQ(tokens.size(), 5u);
}

TEST(Lexer, InvalidUtf8InACommentIsOneError) {
  Diagnostics diagnostics;
  Lex("# bad \xff\xfe\xfd bytes\nstate A", "t.mission", diagnostics);
  ASSERT_EQ(diagnostics.all().size(), 1u);
  EXPECT_EQ(diagnostics.all()[0].code, "E001");
  EXPECT_EQ(diagnostics.all()[0].location.column, 7);
}

TEST(Lexer, UnterminatedStringStopsAtTheEndOfTheLine) {
  Diagnostics diagnostics;
  const auto tokens = Lex("world \"abc\nstate A", "t.mission", diagnostics);
  ASSERT_EQ(diagnostics.all().size(), 1u);
  EXPECT_EQ(diagnostics.all()[0].code, "E002");
  EXPECT_EQ(tokens[1].text, "state");
}

TEST(Lexer, BinaryInputStopsAfterTheErrorLimit) {
  std::string junk;
  for (int i = 0; i < 100000; ++i) junk += static_cast<char>(0x80 + (i % 50)), junk += ' ';
  Diagnostics diagnostics;
  Lex(junk, "t.mission", diagnostics);
  EXPECT_EQ(diagnostics.error_count(), Diagnostics::kMaxErrors + 1);
  EXPECT_EQ(diagnostics.all().back().code, "E099");
}

}  // namespace
}  // namespace sortie::dsl
