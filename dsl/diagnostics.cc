#include "dsl/diagnostics.h"

#include <algorithm>
#include <cstdio>

namespace sortie::dsl {

void Diagnostics::Report(Severity severity, std::string code, const SourceLocation& location,
                         int length, std::string message, std::string hint,
                         std::string_view source) {
  if (truncated_) return;
  if (severity == Severity::kError && error_count_ >= kMaxErrors) {
    truncated_ = true;
    Diagnostic stop;
    stop.code = "E099";
    stop.location = location;
    stop.message = "too many errors; stopping here";
    stop.hint = "fix the errors above first";
    stop.source_line = std::string(SourceLineOf(source, location.line).substr(0, kMaxEchoedLine));
    stop.source_clipped = stop.source_line.size() == kMaxEchoedLine;
    diagnostics_.push_back(std::move(stop));
    ++error_count_;
    return;
  }
  Diagnostic diagnostic;
  diagnostic.severity = severity;
  diagnostic.code = std::move(code);
  diagnostic.location = location;
  diagnostic.length = length < 1 ? 1 : length;
  diagnostic.message = std::move(message);
  diagnostic.hint = std::move(hint);
  const std::string_view line = SourceLineOf(source, location.line);
  if (line.size() > kMaxEchoedLine) {
    const std::size_t column = static_cast<std::size_t>(location.column < 1 ? 1 : location.column);
    const std::size_t begin = column > 80 ? std::min(column - 80, line.size()) : 0;
    diagnostic.source_line = std::string(line.substr(begin, kMaxEchoedLine));
    diagnostic.source_offset = static_cast<int>(begin);
    diagnostic.source_clipped = true;
  } else {
    diagnostic.source_line = std::string(line);
  }
  diagnostics_.push_back(std::move(diagnostic));
  if (severity == Severity::kError) {
    ++error_count_;
  } else {
    ++warning_count_;
  }
}

std::string_view SourceLineOf(std::string_view source, int line) {
  if (line < 1) return {};
  std::size_t start = 0;
  for (int current = 1; current < line; ++current) {
    const std::size_t newline = source.find('\n', start);
    if (newline == std::string_view::npos) return {};
    start = newline + 1;
  }
  std::size_t end = source.find('\n', start);
  if (end == std::string_view::npos) end = source.size();
  std::string_view text = source.substr(start, end - start);
  if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
  return text;
}

namespace {

// Control bytes and non-ASCII bytes in a quoted source line would garble a terminal: show them
// as '?' (column arithmetic is in bytes, so one byte stays one column).
std::string Printable(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte == '\t') continue;
    if (byte < 0x20 || byte >= 0x7f) c = '?';
  }
  return out;
}

}  // namespace

std::size_t Utf8SequenceLength(std::string_view text, std::size_t i) {
  const auto lead = static_cast<unsigned char>(text[i]);
  std::size_t length = 0;
  unsigned minimum = 0;
  unsigned code = 0;
  if (lead < 0x80) return 1;
  if ((lead & 0xE0) == 0xC0) {
    length = 2, minimum = 0x80, code = lead & 0x1F;
  } else if ((lead & 0xF0) == 0xE0) {
    length = 3, minimum = 0x800, code = lead & 0x0F;
  } else if ((lead & 0xF8) == 0xF0) {
    length = 4, minimum = 0x10000, code = lead & 0x07;
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  for (std::size_t k = 1; k < length; ++k) {
    const auto next = static_cast<unsigned char>(text[i + k]);
    if ((next & 0xC0) != 0x80) return 0;
    code = (code << 6) | (next & 0x3F);
  }
  if (code < minimum || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return 0;
  return length;
}

std::string FormatDiagnostic(const Diagnostic& diagnostic) {
  std::string out;
  out += diagnostic.location.file.empty() ? "<input>" : diagnostic.location.file;
  if (diagnostic.location.line > 0) {
    out += ":" + std::to_string(diagnostic.location.line) + ":" +
           std::to_string(diagnostic.location.column);
  }
  out += diagnostic.severity == Severity::kError ? ": error[" : ": warning[";
  out += diagnostic.code + "]: " + Printable(diagnostic.message) + "\n";
  if (diagnostic.location.line > 0 && !diagnostic.source_line.empty()) {
    const std::string number = std::to_string(diagnostic.location.line);
    const std::string gutter(number.size(), ' ');
    const bool head = diagnostic.source_clipped && diagnostic.source_offset > 0;
    const std::string line = (head ? "..." : "") + Printable(diagnostic.source_line) +
                             (diagnostic.source_clipped ? "..." : "");
    out += "  " + number + " | " + line + "\n";
    out += "  " + gutter + " | ";
    const int shown_column = diagnostic.location.column - diagnostic.source_offset + (head ? 3 : 0);
    const auto column = static_cast<std::size_t>(shown_column < 1 ? 1 : shown_column);
    for (std::size_t i = 0; i + 1 < column; ++i) {
      out += i < line.size() && line[i] == '\t' ? '\t' : ' ';
    }
    out += '^';
    std::size_t tildes = static_cast<std::size_t>(diagnostic.length) - 1;
    if (column - 1 + 1 + tildes > line.size()) {
      tildes = line.size() > column ? line.size() - column : 0;
    }
    out += std::string(tildes, '~');
    out += "\n";
  }
  if (!diagnostic.hint.empty()) out += "  hint: " + Printable(diagnostic.hint) + "\n";
  return out;
}

std::string JsonQuote(std::string_view text) {
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte == '"' || byte == '\\') {
      out += '\\';
      out += static_cast<char>(byte);
      ++i;
    } else if (byte == '\n') {
      out += "\\n", ++i;
    } else if (byte == '\t') {
      out += "\\t", ++i;
    } else if (byte == '\r') {
      out += "\\r", ++i;
    } else if (byte < 0x20 || byte == 0x7f) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(byte));
      out += buffer;
      ++i;
    } else if (byte < 0x80) {
      out += static_cast<char>(byte);
      ++i;
    } else {
      const std::size_t length = Utf8SequenceLength(text, i);
      if (length == 0) {
        out += "\\ufffd";
        ++i;
      } else {
        out.append(text.substr(i, length));
        i += length;
      }
    }
  }
  out += '"';
  return out;
}

std::string DiagnosticToJson(const Diagnostic& diagnostic) {
  std::string out = "{\"file\":" + JsonQuote(diagnostic.location.file);
  out += ",\"line\":" + std::to_string(diagnostic.location.line);
  out += ",\"column\":" + std::to_string(diagnostic.location.column);
  out += ",\"length\":" + std::to_string(diagnostic.length);
  out += ",\"severity\":";
  out += diagnostic.severity == Severity::kError ? "\"error\"" : "\"warning\"";
  out += ",\"code\":" + JsonQuote(diagnostic.code);
  out += ",\"message\":" + JsonQuote(diagnostic.message);
  out += ",\"hint\":" + JsonQuote(diagnostic.hint);
  out += "}";
  return out;
}

}  // namespace sortie::dsl
