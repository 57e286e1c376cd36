// The SHA-256 of the source this sortie was built from (every .h and .cc under app/, base/,
// controllers/, dsl/, hw/ and world/, by relative path and content; cmake/source_hash.cmake
// computes it at build time whenever one of them changes). Campaigns record it, and
// `sortie replay` reports a difference instead of pretending that another build must agree.
#pragma once

#include <string_view>

namespace sortie::app {

std::string_view SortieSourceHash();  // 64 hex digits

}  // namespace sortie::app
