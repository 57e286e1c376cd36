// What the robot system measures about its own flight: reference-tracking errors and which
// trajectory trackers flew. Trials copy these into their results (app/trials/trial_result.h).
#pragma once

#include <cstdint>

namespace sortie::app {

// Reference-tracking errors of one trial (Figure 6.10, Table 6.3): mean absolute errors of the
// pose estimate against the controller's reference, over the control periods a trajectory
// controller flew (the whole flight) or over a phase of it (while picking, as Table 6.3).
//
// What counts as a sample: a period with a valid pose estimate and a finite reference, while
// the tracker is tracking. Excluded (and counted in TrackerUsage::excluded_tracking_periods):
// periods after the status monitor declared the controller critical (the mission aborts to the
// autopilot's hover within a tick; what the vehicle does then is not tracking), and periods whose
// position error is above the monitor's divergence bound
// (ControllerStatusMonitorConfig::divergence_position_error, 1 m: "diverging" by the monitor's own
// definition, the time it is measuring before it declares it). So one diverged reference can never
// dominate a campaign's MAE; a trial that diverged says so in excluded_samples and in its failure
// mode.
struct TrackingMetrics {
  double mae_x = 0.0;         // m
  double mae_y = 0.0;         // m
  double mae_z = 0.0;         // m
  double mae_yaw = 0.0;       // rad
  double mae_vx = 0.0;        // m/s
  double mae_vy = 0.0;        // m/s
  double mae_vz = 0.0;        // m/s
  double rms_position = 0.0;  // m, RMS of the 3-D position error norm
  std::int64_t samples = 0;   // pose samples the means are over

  friend bool operator==(const TrackingMetrics&, const TrackingMetrics&) = default;
};

// A span of mission time, s: [begin, end).
struct TimeInterval {
  double begin = 0.0;
  double end = 0.0;
};

// Control periods each trajectory tracker flew in a trial (a mission may switch trackers with
// use_controller), and how the MPC's solves ended (converged within the iteration budget or not).
struct TrackerUsage {
  std::int64_t acceleration_periods = 0;
  std::int64_t mpc_periods = 0;
  std::int64_t mpc_solves = 0;
  std::int64_t mpc_converged_solves = 0;  // the rest spent their iteration budget (plan still used)
  std::int64_t mpc_failed_solves = 0;     // diverged or invalid input: the safe command was sent
  // Periods a tracker flew that TrackingMetrics leave out: diverging or after critical.
  std::int64_t excluded_tracking_periods = 0;

  friend bool operator==(const TrackerUsage&, const TrackerUsage&) = default;
};

}  // namespace sortie::app
