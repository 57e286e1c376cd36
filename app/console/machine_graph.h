// The mission's machine as SVG for the console page: the DOT of dsl/dot_export.h (the same
// drawing as `sortie graph`) rendered by Graphviz `dot -Tsvg`, found on PATH, once at start.
#pragma once

#include <string>

namespace sortie::console {

// Returns the SVG text, or "" with `error` set ("cannot run Graphviz 'dot': No such file...").
std::string RenderDotToSvg(const std::string& dot_text, std::string* error);

}  // namespace sortie::console
