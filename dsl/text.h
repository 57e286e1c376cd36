// Tiny text helpers shared by the line-based readers (event scripts, scenarios).
#pragma once

#include <cctype>
#include <string_view>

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

}  // namespace sortie::dsl
