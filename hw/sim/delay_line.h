// A fixed transport delay for commands (the UART link to the flight controller): a value pushed
// at time t comes out at t + latency. Values come out in push order; Pop() returns the newest
// value that is due, dropping older due ones (the autopilot acts on the latest command).
// Times in seconds on the caller's clock.
#pragma once

#include <deque>
#include <optional>
#include <utility>

namespace sortie::hw::sim {

template <typename T>
class DelayLine {
 public:
  explicit DelayLine(double latency_s = 0.0) : latency_s_(latency_s) {}

  void Push(double time_s, T value) { queue_.emplace_back(time_s + latency_s_, std::move(value)); }

  // The newest value due at `time_s`, nullopt if none became due since the last Pop.
  std::optional<T> Pop(double time_s) {
    std::optional<T> due;
    while (!queue_.empty() && queue_.front().first <= time_s) {
      due = std::move(queue_.front().second);
      queue_.pop_front();
    }
    return due;
  }

  void Clear() { queue_.clear(); }
  bool empty() const { return queue_.empty(); }
  double latency_s() const { return latency_s_; }

 private:
  double latency_s_;
  std::deque<std::pair<double, T>> queue_;
};

}  // namespace sortie::hw::sim
