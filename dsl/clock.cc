#include "dsl/clock.h"

#include <cstdio>
#include <cstdlib>

#include "base/check.h"

namespace sortie::dsl {

namespace {
[[noreturn]] void ClockCheckFailed(const char* what, double now, double requested) {
  char message[160];
  std::snprintf(message, sizeof message, "ManualClock %s (now %.9g s, requested %.9g s)", what, now,
                requested);
  ::sortie::CheckFailed(__FILE__, __LINE__, "monotonic mission clock", message);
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
