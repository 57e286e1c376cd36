// The mission-language lexer: bytes -> tokens with exact 1-based line/column (in bytes).
// Never throws; bad bytes (non-ASCII outside strings and comments, invalid UTF-8, NUL) are
// reported as E001 and skipped, an unterminated string as E002.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "dsl/diagnostics.h"

namespace sortie::dsl {

enum class TokenKind {
  kIdentifier,  // also keywords: the parser treats them contextually
  kNumber,      // 12, 0.8, -1.57, 1e-3 (a leading '-' belongs to the number)
  kString,      // "..." (text keeps the quotes; escapes \" and \\)
  kArrowTail,   // --   (starts `--Event-->`)
  kArrowHead,   // -->
  kFatArrow,    // =>
  kLeftBrace,
  kRightBrace,
  kLeftParen,
  kRightParen,
  kLeftBracket,
  kRightBracket,
  kComma,
  kColon,
  kSlash,
  kEquals,
  kAndAnd,
  kOrOr,
  kBang,
  kPercent,
  kEnd,  // end of input (always the last token)
};

// Human-readable name of a token kind, for "expected X" messages.
const char* TokenKindName(TokenKind kind);

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string_view text;  // a view into the lexed source
  int line = 1;
  int column = 1;
  bool first_on_line = false;  // no other token before it on its line
  bool space_before = false;   // whitespace (or a line start) directly before it
  bool is_integer = false;     // kNumber without '.' or exponent
};

// Lexes `source` (which must outlive the tokens). Diagnostics are located in `file`.
std::vector<Token> Lex(std::string_view source, const std::string& file, Diagnostics& diagnostics);

}  // namespace sortie::dsl
