// Compiler-grade diagnostics for mission files: `file:line:col: error[CODE]: message`, the source
// line with a caret under the offending text, and a hint where one helps; or JSON for tools.
// Every code is listed (with a minimal example) in docs/language.md.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "dsl/mission_model.h"

namespace sortie::dsl {

enum class Severity { kError, kWarning };

struct Diagnostic {
  Severity severity = Severity::kError;
  std::string code;  // "E012", "W003", ...
  SourceLocation location;
  int length = 1;               // bytes underlined from location.column (>= 1)
  std::string message;          // what is wrong, quoting what was found
  std::string hint;             // how to fix it; may be empty
  std::string source_line;      // the text of location.line, without its newline ("" if unknown);
                                // for a line longer than kMaxEchoedLine bytes, an excerpt of that
                                // many bytes around the column, starting at byte `source_offset`
  int source_offset = 0;        // 0-based byte of location.line where source_line starts
  bool source_clipped = false;  // source_line is an excerpt
};

// Longest source line a diagnostic copies and echoes (a 4 MiB one-line file must not be
// echoed, or copied, once per diagnostic).
inline constexpr std::size_t kMaxEchoedLine = 200;

// Collects diagnostics for one check run. Stops collecting errors after `kMaxErrors` (adding one
// final "too many errors" error) so that binary input cannot produce megabytes of output.
class Diagnostics {
 public:
  static constexpr int kMaxErrors = 100;

  // `source` is the text of `location.file`; used only to copy the offending line.
  void Report(Severity severity, std::string code, const SourceLocation& location, int length,
              std::string message, std::string hint, std::string_view source);
  void Error(std::string code, const SourceLocation& location, int length, std::string message,
             std::string hint, std::string_view source) {
    Report(Severity::kError, std::move(code), location, length, std::move(message), std::move(hint),
           source);
  }
  void Warning(std::string code, const SourceLocation& location, int length, std::string message,
               std::string hint, std::string_view source) {
    Report(Severity::kWarning, std::move(code), location, length, std::move(message),
           std::move(hint), source);
  }

  int error_count() const { return error_count_; }
  int warning_count() const { return warning_count_; }
  // True once the error limit was hit (the "too many errors" error is the last one kept).
  bool saturated() const { return truncated_; }
  const std::vector<Diagnostic>& all() const { return diagnostics_; }
  std::vector<Diagnostic> Take() { return std::move(diagnostics_); }

 private:
  std::vector<Diagnostic> diagnostics_;
  int error_count_ = 0;
  int warning_count_ = 0;
  bool truncated_ = false;
};

// The line `line` (1-based) of `source`, without its line terminator; "" when out of range.
std::string_view SourceLineOf(std::string_view source, int line);

// Human-readable form, terminated by a newline:
//   pick.mission:4:33: error[E012]: unknown action 'tkeoff'
//       4 | Landed --Takeoff--> TakingOff / tkeoff
//         |                                 ^~~~~~
//     hint: did you mean 'takeoff'?
std::string FormatDiagnostic(const Diagnostic& diagnostic);

// One JSON object (no trailing newline): {"file":..,"line":..,"column":..,"length":..,
// "severity":"error"|"warning","code":..,"message":..,"hint":..}. Invalid UTF-8 becomes U+FFFD.
std::string DiagnosticToJson(const Diagnostic& diagnostic);

// Length in bytes of the valid UTF-8 sequence starting at text[i] (1 for ASCII), 0 if invalid
// (overlong, surrogate, truncated, > U+10FFFF). Precondition: i < text.size().
std::size_t Utf8SequenceLength(std::string_view text, std::size_t i);

// A JSON string literal (with quotes) of `text`, escaping controls and replacing invalid UTF-8.
std::string JsonQuote(std::string_view text);

}  // namespace sortie::dsl
