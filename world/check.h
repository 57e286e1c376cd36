// Always-on internal invariant checks for world/. A failed check is a bug in sortie, not bad user
// input (that is a WorldFileError): it prints the condition and message and aborts.
#pragma once

#include <string_view>

namespace sortie::world::internal {

[[noreturn]] void CheckFailed(std::string_view condition, std::string_view message,
                              std::string_view file, int line);

}  // namespace sortie::world::internal

#define SORTIE_WORLD_CHECK(condition, message)                                           \
  do {                                                                                   \
    if (!(condition)) {                                                                  \
      ::sortie::world::internal::CheckFailed(#condition, (message), __FILE__, __LINE__); \
    }                                                                                    \
  } while (false)
