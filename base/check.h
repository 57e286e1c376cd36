// One way to check an invariant, for every layer (std only, header-only; DESIGN.md lets every
// folder include base/).
//
//   SORTIE_CHECK(condition, message)        a programming error: the condition can only fail
//                                           through a bug in sortie. Prints
//                                           "sortie: FILE:LINE: check failed: CONDITION: MESSAGE"
//                                           on stderr and aborts. Never for user input.
//   SORTIE_CHECK_INPUT(condition, message)  bad input (a file, an argument, a frame): throws
//                                           sortie::InputError carrying the message, which
//                                           should say where ("FILE:LINE: what was expected").
//                                           The command line reports it and exits 2
//                                           (app/cli/commands.h, kExitUsage).
//
// `message` is anything a std::string can be built from (a literal, a std::string, a
// concatenation); it is evaluated only when the check fails.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

namespace sortie {

// Bad input, with its location in the message. Subsystems may derive their own error types.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What SORTIE_CHECK calls on failure; for a check whose message needs formatting first.
[[noreturn]] inline void CheckFailed(const char* file, int line, const char* condition,
                                     std::string_view message) {
  std::fprintf(stderr, "sortie: %s:%d: check failed: %s: %.*s\n", file, line, condition,
               static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
  std::abort();
}

}  // namespace sortie

#define SORTIE_CHECK(condition, message)                                           \
  do {                                                                             \
    if (!(condition)) {                                                            \
      ::sortie::CheckFailed(__FILE__, __LINE__, #condition, std::string(message)); \
    }                                                                              \
  } while (false)

#define SORTIE_CHECK_INPUT(condition, message)                          \
  do {                                                                  \
    if (!(condition)) throw ::sortie::InputError(std::string(message)); \
  } while (false)
