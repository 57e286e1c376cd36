// Tiny text helpers shared by the line-based readers (event scripts, scenarios).
#pragma once

#include <cctype>
#include <string_view>
#include <vector>

namespace sortie::dsl {

// `text` without leading and trailing white space.
inline std::string_view TrimSpaces(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) {
    text.remove_prefix(1);
  }
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
    text.remove_suffix(1);
  }
  return text;
}

// One line of a line-oriented script (event scripts, scenarios): its 1-based number and its text
// without a `#` comment (outside "double quotes") and without surrounding white space.
struct ScriptLine {
  int number = 0;
  std::string_view text;  // a view into the script's text
};

// The non-blank lines of `text` ("\n"-separated; a "\r" before it is white space).
inline std::vector<ScriptLine> ScriptLines(std::string_view text) {
  std::vector<ScriptLine> lines;
  int number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++number;
    bool in_string = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '"') in_string = !in_string;
      if (line[i] == '#' && !in_string) {
        line = line.substr(0, i);
        break;
      }
    }
    line = TrimSpaces(line);
    if (!line.empty()) lines.push_back({number, line});
  }
  return lines;
}

}  // namespace sortie::dsl
