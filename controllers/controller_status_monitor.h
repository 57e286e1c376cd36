// The controller status the state machine reads (types.h ControllerStatus): active, converged
// (reference finished and the vehicle within position, velocity and yaw tolerances for a settle
// time) or critical (diverging, saturated too long, non-finite input). Diverging is either a
// large error for a short time or a moderate error that does not go away (a degraded motor or a
// saturated actuator leaves the tracker with a standing error it cannot remove): the monitor
// judges only what it sees, never a fault flag. Critical latches until
// Activate() or Deactivate(): a mission reacts to it once, it does not flicker.
//
// Update() is called once per control step with that step's state, reference and controller
// output flags; all durations are measured by the dt passed in (the mission clock), never by a
// wall clock. Errors are reference − state in the world frame, m, m/s, rad (wrapped).
#pragma once

#include "controllers/types.h"

namespace sortie::controllers {

struct ControllerStatusMonitorConfig {
  double position_tolerance = 0.05;        // m, ‖e_p‖ for convergence
  double velocity_tolerance = 0.1;         // m/s, ‖e_v‖ for convergence
  double yaw_tolerance = 0.05;             // rad, |e_ψ| for convergence
  double settle_time = 0.2;                // s within the tolerances before kConverged
  double divergence_position_error = 1.0;  // m, ‖e_p‖ above which the tracker is diverging
  double divergence_time = 0.5;            // s above that bound before kCritical
  // A standing error: ‖e_p‖ above this for persistent_error_time is diverging too (a healthy
  // tracker on the plant keeps ‖e_p‖ within a few cm; 0.35 m is many times that).
  double persistent_error_position = 0.35;  // m
  double persistent_error_time = 3.0;       // s
  double max_saturation_time = 2.0;         // s of continuous saturation before kCritical
};

class ControllerStatusMonitor {
 public:
  explicit ControllerStatusMonitor(ControllerStatusMonitorConfig config = {});

  // Starts monitoring a new reference (clears timers and a latched critical status).
  void Activate();
  // Stops monitoring (kInactive), e.g. on abort.
  void Deactivate();

  // dt: s since the previous Update (non-finite or negative counts as 0).
  // reference_finished: the reference has reached its end (ReferenceTrajectory::Finished).
  // saturated: a command limit acted this step. input_valid: false if the controller rejected
  // its input (AccelerationControllerOutput::input_valid).
  ControllerStatus Update(double dt, const QuadrotorState& state, const ReferencePoint& reference,
                          bool reference_finished, bool saturated, bool input_valid = true);

  // A failure the controller found itself (e.g. the MPC's solve diverged): critical now, latched.
  void ReportCritical(CriticalReason reason);
  ControllerStatus status() const { return status_; }
  CriticalReason critical_reason() const { return reason_; }
  // Errors of the last valid Update.
  double position_error() const { return position_error_; }
  double velocity_error() const { return velocity_error_; }
  double yaw_error() const { return yaw_error_; }

 private:
  void MakeCritical(CriticalReason reason);

  ControllerStatusMonitorConfig config_;
  ControllerStatus status_ = ControllerStatus::kInactive;
  CriticalReason reason_ = CriticalReason::kNone;
  double within_tolerance_time_ = 0.0;
  double diverging_time_ = 0.0;
  double persistent_error_time_ = 0.0;
  double saturated_time_ = 0.0;
  double position_error_ = 0.0;
  double velocity_error_ = 0.0;
  double yaw_error_ = 0.0;
};

}  // namespace sortie::controllers
