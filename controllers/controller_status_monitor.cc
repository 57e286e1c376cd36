#include "controllers/controller_status_monitor.h"

#include <cmath>

namespace sortie::controllers {

ControllerStatusMonitor::ControllerStatusMonitor(ControllerStatusMonitorConfig config)
    : config_(config) {}

void ControllerStatusMonitor::Activate() {
  status_ = ControllerStatus::kActive;
  reason_ = CriticalReason::kNone;
  within_tolerance_time_ = 0.0;
  diverging_time_ = 0.0;
  persistent_error_time_ = 0.0;
  saturated_time_ = 0.0;
}

void ControllerStatusMonitor::Deactivate() {
  Activate();
  status_ = ControllerStatus::kInactive;
}

void ControllerStatusMonitor::ReportCritical(CriticalReason reason) {
  if (status_ == ControllerStatus::kInactive) return;
  MakeCritical(reason == CriticalReason::kNone ? CriticalReason::kDiverging : reason);
}

void ControllerStatusMonitor::MakeCritical(CriticalReason reason) {
  status_ = ControllerStatus::kCritical;
  reason_ = reason;
}

ControllerStatus ControllerStatusMonitor::Update(double dt, const QuadrotorState& state,
                                                 const ReferencePoint& reference,
                                                 bool reference_finished, bool saturated,
                                                 bool input_valid) {
  if (status_ == ControllerStatus::kInactive || status_ == ControllerStatus::kCritical) {
    return status_;
  }
  if (!input_valid || !AllFinite(state) || !AllFinite(reference)) {
    MakeCritical(CriticalReason::kNonFiniteInput);
    return status_;
  }
  if (!(std::isfinite(dt) && dt > 0.0)) dt = 0.0;

  position_error_ = (reference.position - state.position).norm();
  velocity_error_ = (reference.velocity - state.velocity).norm();
  yaw_error_ = std::abs(WrapAngle(reference.yaw - state.yaw()));

  diverging_time_ =
      position_error_ > config_.divergence_position_error ? diverging_time_ + dt : 0.0;
  if (position_error_ > config_.divergence_position_error &&
      diverging_time_ >= config_.divergence_time) {
    MakeCritical(CriticalReason::kDiverging);
    return status_;
  }
  persistent_error_time_ =
      position_error_ > config_.persistent_error_position ? persistent_error_time_ + dt : 0.0;
  if (persistent_error_time_ >= config_.persistent_error_time && persistent_error_time_ > 0.0) {
    MakeCritical(CriticalReason::kDiverging);
    return status_;
  }
  saturated_time_ = saturated ? saturated_time_ + dt : 0.0;
  if (saturated && saturated_time_ >= config_.max_saturation_time) {
    MakeCritical(CriticalReason::kSaturatedTooLong);
    return status_;
  }

  const bool within = reference_finished && position_error_ <= config_.position_tolerance &&
                      velocity_error_ <= config_.velocity_tolerance &&
                      yaw_error_ <= config_.yaw_tolerance;
  within_tolerance_time_ = within ? within_tolerance_time_ + dt : 0.0;
  status_ = within && within_tolerance_time_ >= config_.settle_time ? ControllerStatus::kConverged
                                                                    : ControllerStatus::kActive;
  return status_;
}

}  // namespace sortie::controllers
