// The run-time side of fault injection: turns a trial's FaultSchedule into start and end edges
// as sim time advances and gripper events arrive. World-independent: SimHardware applies the
// effects (drops the object, silences a driver, ...) and records them in the log kept here.
#pragma once

#include <string>
#include <vector>

#include "hw/sim/fault_scenario.h"

namespace sortie::hw::sim {

// A fault starting or ending at a time (sim seconds).
struct FaultEdge {
  FaultKind kind = FaultKind::kCameraStops;
  std::size_t index = 0;  // into FaultInjector::Faults()
  double time_s = 0.0;
  bool started = true;  // false: ended
};

// What was injected in a trial, for the trial database beside the diagnosis and for tests. A
// start record says what the simulator changed in the plant or a sensor ("magnet holding force
// 0.5 N"); `took_effect` turns true (with `effect_time_s` and `effect`) only once the change made
// a physical or measured difference (a package came off, a sample was withheld, a switch reading
// differed from the truth, a knocked package moved). A fault that never took effect must not be
// blamed for anything; nothing may derive a trial's outcome from these records.
struct FaultRecord {
  double time_s = 0.0;
  FaultKind kind = FaultKind::kCameraStops;
  std::string key;  // scenario key, e.g. "faults.camera_stops"
  bool started = true;
  std::string detail;
  std::size_t index = 0;  // into FaultInjector::Faults()
  bool took_effect = false;
  double effect_time_s = 0.0;
  std::string effect;
};

class FaultInjector {
 public:
  FaultInjector() = default;  // injects nothing
  explicit FaultInjector(FaultSchedule schedule);

  // Advances to `time_s` (non-decreasing) and returns the edges crossed since the last call, in
  // time order (schedule order for equal times). A fault whose window closes before its onset
  // never starts.
  std::vector<FaultEdge> Advance(double time_s);

  // Gripper events arm the event-triggered faults whose window contains `time_s`: the fault
  // starts `delay_s` later. Each scheduled fault triggers at most once unless Rearm()ed.
  void NotifyGripperAttached(double time_s);
  void NotifyGripperReleased(double time_s);
  // Puts an event-triggered fault that started without anything to act on (the object was
  // released before the drop) back to waiting for its event.
  void Rearm(std::size_t index);

  // Level queries: the first active fault of `kind`, or nullptr.
  const ScheduledFault* Active(FaultKind kind) const;
  bool IsActive(FaultKind kind) const { return Active(kind) != nullptr; }

  const std::vector<ScheduledFault>& Faults() const { return schedule_.Faults(); }
  bool Enabled() const { return schedule_.OccurringCount() > 0; }

  void Record(double time_s, const FaultEdge& edge, std::string detail);
  // The fault `index` made a difference at `time_s`: marks its latest start record (once).
  void MarkEffect(std::size_t index, double time_s, std::string effect);
  bool TookEffect(std::size_t index) const;
  const std::vector<FaultRecord>& Log() const { return log_; }

 private:
  enum class Phase { kNotOccurring, kWaitingForEvent, kScheduled, kActive, kDone };
  struct Runtime {
    Phase phase = Phase::kNotOccurring;
    double start_s = kForever;
    double end_s = kForever;
  };
  void Trigger(std::size_t index, double time_s);

  FaultSchedule schedule_;
  std::vector<Runtime> runtime_;
  std::vector<FaultRecord> log_;
  double time_s_ = 0.0;
};

}  // namespace sortie::hw::sim
