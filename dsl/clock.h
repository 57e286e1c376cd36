// The mission clock: the only source of time for engines and behaviours. Timeouts (the engine's)
// and `for:` durations (the behaviours') are both measured on it, so the same mission behaves the
// same in simulation (a ManualClock advanced by the simulation loop or a test) and on hardware
// (a WallClock). Nothing in mission logic reads std::chrono::system_clock.
#pragma once

#include <chrono>

namespace sortie::dsl {

// Seconds of mission time since the run began. Monotonic (never decreases).
class MissionClock {
 public:
  virtual ~MissionClock() = default;
  virtual double Now() const = 0;
};

// Simulated time, advanced explicitly by its owner (simulation loop, scenario, test).
// Not thread-safe: read and advanced on the engine's thread.
class ManualClock final : public MissionClock {
 public:
  explicit ManualClock(double start_seconds = 0.0) : now_(start_seconds) {}
  double Now() const override { return now_; }
  // Moves time forward by `seconds` (>= 0; a negative step is a programming error and aborts).
  void Advance(double seconds);
  // Sets the time; must not be earlier than Now() (aborts otherwise).
  void Set(double seconds);

 private:
  double now_;
};

// Wall time from std::chrono::steady_clock, zero at construction. Used on hardware only.
class WallClock final : public MissionClock {
 public:
  WallClock() : start_(std::chrono::steady_clock::now()) {}
  double Now() const override;

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace sortie::dsl
