// The mission-language parser: tokens -> ast::MissionFile. Recovers at the next line that starts
// a declaration, so one run reports several syntax errors (E003). Guards nested deeper than
// kMaxGuardDepth or larger than kMaxGuardNodes are refused (E004) so that recursion is bounded.
#pragma once

#include <string>
#include <string_view>

#include "dsl/ast.h"
#include "dsl/diagnostics.h"

namespace sortie::dsl {

inline constexpr int kMaxGuardDepth = 32;
inline constexpr int kMaxGuardNodes = 256;

// Lexes and parses `source` (the text of `file`). Never throws on any input.
ast::MissionFile ParseMission(std::string_view source, const std::string& file,
                              Diagnostics& diagnostics);

// Unit names the language knows, with their dimension and factor to SI. nullptr if unknown.
struct UnitInfo {
  const char* name;
  Dimension dimension;
  double to_si;
};
const UnitInfo* FindUnit(std::string_view name);

}  // namespace sortie::dsl
