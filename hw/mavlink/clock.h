// The time source of the MAVLink driver and vehicle endpoint: every timeout, heartbeat period and
// setpoint-stream deadline is measured on it. Tests advance a ManualClock; the app hands over a
// SteadyClock (or its mission clock through FunctionClock). Seconds, monotonic.
#pragma once

#include <chrono>
#include <functional>

namespace sortie::hw::mavlink {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double Now() const = 0;
};

// Time advanced by its owner. Advance() with a negative step is ignored (time never goes back).
class ManualClock final : public Clock {
 public:
  explicit ManualClock(double start_s = 0.0) : now_s_(start_s) {}
  double Now() const override { return now_s_; }
  void Advance(double seconds) {
    if (seconds > 0.0) now_s_ += seconds;
  }

 private:
  double now_s_;
};

// Wall time from std::chrono::steady_clock, zero at construction: for hardware only.
class SteadyClock final : public Clock {
 public:
  SteadyClock() : start_(std::chrono::steady_clock::now()) {}
  double Now() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Any other clock (the app's mission clock) behind a callable.
class FunctionClock final : public Clock {
 public:
  explicit FunctionClock(std::function<double()> now) : now_(std::move(now)) {}
  double Now() const override { return now_(); }

 private:
  std::function<double()> now_;
};

}  // namespace sortie::hw::mavlink
