#include "dsl/lexer.h"

namespace sortie::dsl {

const char* TokenKindName(TokenKind kind) {
  switch (kind) {
    case TokenKind::kIdentifier:
      return "a name";
    case TokenKind::kNumber:
      return "a number";
    case TokenKind::kString:
      return "a string";
    case TokenKind::kArrowTail:
      return "'--'";
    case TokenKind::kArrowHead:
      return "'-->'";
    case TokenKind::kFatArrow:
      return "'=>'";
    case TokenKind::kLeftBrace:
      return "'{'";
    case TokenKind::kRightBrace:
      return "'}'";
    case TokenKind::kLeftParen:
      return "'('";
    case TokenKind::kRightParen:
      return "')'";
    case TokenKind::kLeftBracket:
      return "'['";
    case TokenKind::kRightBracket:
      return "']'";
    case TokenKind::kComma:
      return "','";
    case TokenKind::kColon:
      return "':'";
    case TokenKind::kSlash:
      return "'/'";
    case TokenKind::kEquals:
      return "'='";
    case TokenKind::kAndAnd:
      return "'&&'";
    case TokenKind::kOrOr:
      return "'||'";
    case TokenKind::kBang:
      return "'!'";
    case TokenKind::kPercent:
      return "'%'";
    case TokenKind::kEnd:
      return "end of file";
  }
  return "a token";
}

namespace {

bool IsIdentifierStart(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool IsDigit(char c) { return c >= '0' && c <= '9'; }
bool IsIdentifierPart(char c) { return IsIdentifierStart(c) || IsDigit(c); }

class Lexer {
 public:
  Lexer(std::string_view source, const std::string& file, Diagnostics& diagnostics)
      : source_(source), file_(file), diagnostics_(diagnostics) {}

  std::vector<Token> Run() {
    std::vector<Token> tokens;
    while (true) {
      SkipSpaceAndComments();
      if (position_ >= source_.size() || diagnostics_.saturated()) break;
      Token token;
      token.line = line_;
      token.column = Column();
      token.first_on_line = !token_on_line_;
      token.space_before = space_before_;
      if (LexToken(token)) {
        token_on_line_ = true;
        space_before_ = false;
        tokens.push_back(token);
      }
    }
    Token end;
    end.kind = TokenKind::kEnd;
    end.line = line_;
    end.column = Column();
    end.first_on_line = true;
    end.space_before = true;
    tokens.push_back(end);
    return tokens;
  }

 private:
  int Column() const { return static_cast<int>(position_ - line_start_) + 1; }
  char Peek(std::size_t ahead = 0) const {
    return position_ + ahead < source_.size() ? source_[position_ + ahead] : '\0';
  }
  void NewLine() {
    ++line_;
    line_start_ = position_;
    token_on_line_ = false;
    space_before_ = true;
  }
  SourceLocation Here() const { return {file_, line_, Column()}; }

  void SkipSpaceAndComments() {
    while (position_ < source_.size()) {
      const char c = source_[position_];
      if (c == '\n') {
        ++position_;
        NewLine();
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++position_;
        space_before_ = true;
      } else if (c == '#') {
        while (position_ < source_.size() && source_[position_] != '\n') {
          if (!SkipCharacterCheckingUtf8("comment")) return;
        }
        space_before_ = true;
      } else {
        return;
      }
    }
  }

  // Advances over one (possibly multi-byte) character; reports invalid UTF-8 once per run of
  // bad bytes. Returns false when diagnostics are saturated.
  bool SkipCharacterCheckingUtf8(const char* where) {
    const std::size_t length = Utf8SequenceLength(source_, position_);
    if (length == 0) {
      diagnostics_.Error("E001", Here(), 1, std::string("invalid UTF-8 byte in ") + where,
                         "mission files are UTF-8 text", source_);
      ++position_;
      while (position_ < source_.size() && source_[position_] != '\n' &&
             Utf8SequenceLength(source_, position_) == 0) {
        ++position_;
      }
      return !diagnostics_.saturated();
    }
    position_ += length;
    return true;
  }

  bool LexToken(Token& token) {
    const std::size_t start = position_;
    const char c = source_[position_];
    auto single = [&](TokenKind kind, std::size_t length) {
      token.kind = kind;
      position_ += length;
      token.text = source_.substr(start, length);
      return true;
    };
    if (IsIdentifierStart(c)) {
      while (position_ < source_.size() && IsIdentifierPart(source_[position_])) ++position_;
      token.kind = TokenKind::kIdentifier;
      token.text = source_.substr(start, position_ - start);
      return true;
    }
    if (IsDigit(c) || (c == '-' && IsDigit(Peek(1)))) return LexNumber(token);
    switch (c) {
      case '-':
        if (Peek(1) == '-' && Peek(2) == '>') return single(TokenKind::kArrowHead, 3);
        if (Peek(1) == '-') return single(TokenKind::kArrowTail, 2);
        break;
      case '=':
        if (Peek(1) == '>') return single(TokenKind::kFatArrow, 2);
        return single(TokenKind::kEquals, 1);
      case '&':
        if (Peek(1) == '&') return single(TokenKind::kAndAnd, 2);
        break;
      case '|':
        if (Peek(1) == '|') return single(TokenKind::kOrOr, 2);
        break;
      case '{':
        return single(TokenKind::kLeftBrace, 1);
      case '}':
        return single(TokenKind::kRightBrace, 1);
      case '(':
        return single(TokenKind::kLeftParen, 1);
      case ')':
        return single(TokenKind::kRightParen, 1);
      case '[':
        return single(TokenKind::kLeftBracket, 1);
      case ']':
        return single(TokenKind::kRightBracket, 1);
      case ',':
        return single(TokenKind::kComma, 1);
      case ':':
        return single(TokenKind::kColon, 1);
      case '/':
        return single(TokenKind::kSlash, 1);
      case '!':
        return single(TokenKind::kBang, 1);
      case '%':
        return single(TokenKind::kPercent, 1);
      case '"':
        return LexString(token);
      default:
        break;
    }
    const auto byte = static_cast<unsigned char>(c);
    std::string shown;
    if (byte >= 0x20 && byte < 0x7f) {
      shown = std::string("'") + c + "'";
    } else {
      static const char* kHex = "0123456789abcdef";
      shown = std::string("byte 0x") + kHex[byte >> 4] + kHex[byte & 15];
    }
    std::string hint;
    if (c == '&') hint = "the logical and is '&&'";
    if (c == '|') hint = "the logical or is '||'";
    if (c == '-') hint = "a transition is written `Source --Event--> Target`";
    if (byte >= 0x80)
      hint = "names and symbols are ASCII; other text belongs in a comment or string";
    diagnostics_.Error("E001", Here(), 1, "unexpected " + shown, hint, source_);
    // Skip the whole (valid or not) character and any run of further junk on this line.
    const std::size_t length = Utf8SequenceLength(source_, position_);
    position_ += length == 0 ? 1 : length;
    while (position_ < source_.size()) {
      const char next = source_[position_];
      const auto next_byte = static_cast<unsigned char>(next);
      if (next_byte < 0x80 && next_byte >= 0x20) break;
      if (next == '\n' || next == '\t' || next == '\r') break;
      ++position_;
    }
    space_before_ = true;
    return false;
  }

  bool LexNumber(Token& token) {
    const std::size_t start = position_;
    if (source_[position_] == '-') ++position_;
    token.is_integer = true;
    while (IsDigit(Peek())) ++position_;
    if (Peek() == '.' && IsDigit(Peek(1))) {
      token.is_integer = false;
      ++position_;
      while (IsDigit(Peek())) ++position_;
    }
    if ((Peek() == 'e' || Peek() == 'E') &&
        (IsDigit(Peek(1)) || ((Peek(1) == '-' || Peek(1) == '+') && IsDigit(Peek(2))))) {
      token.is_integer = false;
      position_ += 2;
      while (IsDigit(Peek())) ++position_;
    }
    token.kind = TokenKind::kNumber;
    token.text = source_.substr(start, position_ - start);
    return true;
  }

  bool LexString(Token& token) {
    const std::size_t start = position_;
    const SourceLocation opening = Here();
    ++position_;
    while (position_ < source_.size()) {
      const char c = source_[position_];
      if (c == '"') {
        ++position_;
        token.kind = TokenKind::kString;
        token.text = source_.substr(start, position_ - start);
        return true;
      }
      if (c == '\n') break;
      if (c == '\\' && (Peek(1) == '"' || Peek(1) == '\\')) {
        position_ += 2;
        continue;
      }
      if (!SkipCharacterCheckingUtf8("string")) return false;
    }
    diagnostics_.Error("E002", opening, static_cast<int>(position_ - start), "unterminated string",
                       "close it with '\"' on the same line", source_);
    return false;
  }

  std::string_view source_;
  const std::string& file_;
  Diagnostics& diagnostics_;
  std::size_t position_ = 0;
  std::size_t line_start_ = 0;
  int line_ = 1;
  bool token_on_line_ = false;
  bool space_before_ = true;
};

}  // namespace

std::vector<Token> Lex(std::string_view source, const std::string& file, Diagnostics& diagnostics) {
  return Lexer(source, file, diagnostics).Run();
}

}  // namespace sortie::dsl
