#include "world/check.h"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace sortie::world::internal {

void CheckFailed(std::string_view condition, std::string_view message, std::string_view file,
                 int line) {
  std::fprintf(stderr, "%s:%d: internal check failed: %s: %s\n", std::string(file).c_str(), line,
               std::string(condition).c_str(), std::string(message).c_str());
  std::abort();
}

}  // namespace sortie::world::internal
