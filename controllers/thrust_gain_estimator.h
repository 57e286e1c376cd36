// Thrust-gain estimator, thesis §6.4.1, (6.7)-(6.9). The thrust gain k_t maps the normalised
// thrust command u (0-100) to the body-z acceleration it produces, with the vehicle's mass folded
// in (a = k_t R e_3 u + g, (6.7)); it falls as the battery drains and jumps when a package is
// picked or dropped. Each update takes one IMU sample:
//
//   k_t,i = e_3ᵀ (a_b − Rᵀ g) / u                  (6.8)
//   k̄_t,i+1 = (1 − λ) k̄_t,i + λ k_t,i              (6.9)
//
// where u is the command sent command_delay_steps updates earlier (the autopilot and IMU lag the
// command), a_b is the vehicle's acceleration in the body frame (gravity not included, m/s^2)
// and R the body attitude (ZYX Euler angles, types.h). Raw samples and the estimate are clamped
// to [min_thrust_gain, max_thrust_gain]; samples with a small command or non-finite entries are
// skipped. SignalPayloadChange() switches to the faster pickup_mixing_gain for pickup_duration
// seconds, so the estimate catches a pickup or drop within about a second instead of drifting.
#pragma once

#include <Eigen/Core>
#include <deque>

#include "controllers/exponential_filter.h"

namespace sortie::controllers {

struct ThrustGainEstimatorConfig {
  double initial_thrust_gain = 0.2;  // (m/s^2) per normalised unit
  double mixing_gain = 0.02;         // λ of (6.9) in steady flight
  double pickup_mixing_gain = 0.1;   // λ after SignalPayloadChange
  double pickup_duration = 1.0;      // s of fast mixing after a payload change
  double min_thrust_gain = 0.05;     // clamp
  double max_thrust_gain = 0.6;      // clamp
  int command_delay_steps = 0;       // updates between a command and the sample it explains
  double min_thrust_command = 5.0;   // normalised; below this (6.8) is not used
};

class ThrustGainEstimator {
 public:
  explicit ThrustGainEstimator(ThrustGainEstimatorConfig config = {});

  // One update per control step. dt: s since the previous update; thrust_command: the command
  // sent at this step; euler_angles, body_acceleration: this step's IMU sample. Returns true if
  // the sample was used.
  bool Update(double dt, double thrust_command, const Eigen::Vector3d& euler_angles,
              const Eigen::Vector3d& body_acceleration);

  // A package was picked or dropped: mix faster for pickup_duration.
  void SignalPayloadChange();

  // Back to initial_thrust_gain, the delay buffer emptied.
  void Reset();

  double thrust_gain() const { return filter_.value(); }
  bool in_fast_mixing() const { return fast_mixing_time_left_ > 0.0; }
  int used_samples() const { return used_samples_; }

 private:
  ThrustGainEstimatorConfig config_;
  ExponentialFilter<double> filter_;
  std::deque<double> command_history_;
  double fast_mixing_time_left_ = 0.0;
  int used_samples_ = 0;
};

}  // namespace sortie::controllers
