#include "hw/sim/fault_injector.h"

#include <algorithm>

namespace sortie::hw::sim {

FaultInjector::FaultInjector(FaultSchedule schedule) : schedule_(std::move(schedule)) {
  runtime_.resize(schedule_.Faults().size());
  for (std::size_t i = 0; i < runtime_.size(); ++i) {
    const ScheduledFault& fault = schedule_.Faults()[i];
    if (!fault.occurs) continue;
    if (IsEventTriggered(fault.spec.kind)) {
      runtime_[i].phase = Phase::kWaitingForEvent;
    } else {
      runtime_[i].phase = Phase::kScheduled;
      runtime_[i].start_s = fault.onset_s;
      runtime_[i].end_s = std::min(fault.onset_s + fault.spec.duration_s, fault.spec.window.end_s);
    }
  }
}

void FaultInjector::Trigger(std::size_t index, double time_s) {
  const ScheduledFault& fault = schedule_.Faults()[index];
  Runtime& runtime = runtime_[index];
  if (runtime.phase != Phase::kWaitingForEvent || !fault.spec.window.Contains(time_s)) return;
  runtime.phase = Phase::kScheduled;
  runtime.start_s = time_s + fault.delay_s;
  runtime.end_s = runtime.start_s + fault.spec.duration_s;
}

void FaultInjector::NotifyGripperAttached(double time_s) {
  for (std::size_t i = 0; i < runtime_.size(); ++i) {
    const FaultKind kind = schedule_.Faults()[i].spec.kind;
    if (kind == FaultKind::kGripperFailsToHold || kind == FaultKind::kMocapLostWhileGripping) {
      Trigger(i, time_s);
    }
  }
}

void FaultInjector::NotifyGripperReleased(double time_s) {
  for (std::size_t i = 0; i < runtime_.size(); ++i) {
    if (schedule_.Faults()[i].spec.kind == FaultKind::kObjectMisplacedOnShelf) Trigger(i, time_s);
  }
}

void FaultInjector::Rearm(std::size_t index) {
  if (index >= runtime_.size() || !IsEventTriggered(schedule_.Faults()[index].spec.kind)) return;
  runtime_[index] = Runtime{Phase::kWaitingForEvent, kForever, kForever};
}

std::vector<FaultEdge> FaultInjector::Advance(double time_s) {
  time_s_ = std::max(time_s_, time_s);
  std::vector<FaultEdge> edges;
  for (std::size_t i = 0; i < runtime_.size(); ++i) {
    Runtime& runtime = runtime_[i];
    const FaultKind kind = schedule_.Faults()[i].spec.kind;
    if (runtime.phase == Phase::kScheduled && time_s_ >= runtime.start_s) {
      if (runtime.start_s >= runtime.end_s) {
        runtime.phase = Phase::kDone;  // the window closed first
        continue;
      }
      runtime.phase = Phase::kActive;
      edges.push_back({kind, i, runtime.start_s, true});
    }
    if (runtime.phase == Phase::kActive && time_s_ >= runtime.end_s) {
      runtime.phase = Phase::kDone;
      edges.push_back({kind, i, runtime.end_s, false});
    }
  }
  std::stable_sort(edges.begin(), edges.end(),
                   [](const FaultEdge& a, const FaultEdge& b) { return a.time_s < b.time_s; });
  return edges;
}

const ScheduledFault* FaultInjector::Active(FaultKind kind) const {
  for (std::size_t i = 0; i < runtime_.size(); ++i) {
    if (runtime_[i].phase == Phase::kActive && schedule_.Faults()[i].spec.kind == kind) {
      return &schedule_.Faults()[i];
    }
  }
  return nullptr;
}

void FaultInjector::Record(double time_s, const FaultEdge& edge, std::string detail) {
  FaultRecord record;
  record.time_s = time_s;
  record.kind = edge.kind;
  record.key = schedule_.Faults()[edge.index].spec.key;
  record.started = edge.started;
  record.detail = std::move(detail);
  record.index = edge.index;
  log_.push_back(std::move(record));
}

void FaultInjector::MarkEffect(std::size_t index, double time_s, std::string effect) {
  for (auto it = log_.rbegin(); it != log_.rend(); ++it) {
    if (it->index != index || !it->started) continue;
    if (!it->took_effect) {
      it->took_effect = true;
      it->effect_time_s = time_s;
      it->effect = std::move(effect);
    }
    return;
  }
}

bool FaultInjector::TookEffect(std::size_t index) const {
  for (auto it = log_.rbegin(); it != log_.rend(); ++it) {
    if (it->index == index && it->started) return it->took_effect;
  }
  return false;
}

}  // namespace sortie::hw::sim
