#include "dsl/clock.h"

#include <cstdio>
#include <cstdlib>

namespace sortie::dsl {

namespace {
[[noreturn]] void ClockCheckFailed(const char* what, double now, double requested) {
  std::fprintf(stderr, "sortie: internal error: ManualClock %s (now %.9g s, requested %.9g s)\n",
               what, now, requested);
  std::abort();
}
}  // namespace

void ManualClock::Advance(double seconds) {
  if (!(seconds >= 0.0)) ClockCheckFailed("cannot go backwards", now_, seconds);
  now_ += seconds;
}

void ManualClock::Set(double seconds) {
  if (!(seconds >= now_)) ClockCheckFailed("cannot be set into the past", now_, seconds);
  now_ = seconds;
}

double WallClock::Now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

}  // namespace sortie::dsl
