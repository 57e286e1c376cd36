// Acceleration-based trajectory tracking controller for an autopilot with a roll-pitch-yaw
// rate-thrust interface (thesis §6.3.1, equations (6.1)-(6.6)).
//
//   a_d = K_p e_p + K_d e_v + p̈_r                                   (6.1)
//   u_t = ‖a_d − g‖,  ā_d = (a_d − g) / u_t                           (6.3)
//   φ_d = asin(ā_x sin ψ − ā_y cos ψ)                                 (6.4)
//   θ_d = atan2(ā_x cos ψ + ā_y sin ψ, ā_z)                           (6.5)
//   ψ̇_d = k_ψ wrap(ψ_r − ψ) + ψ̇_r                                    (6.6)
//   thrust = u_t / k_t  (normalised 0-100, k_t the thrust gain of (6.7))
//
// Sign conventions: g = (0, 0, −9.81) m/s^2 in the world frame (types.h), so the thesis's
// (6.2)-(6.3), written with g pointing up, read a = R e_3 u_t + g and u_t = ‖a_d − g‖ here; the
// thesis's (6.6) has the error as ψ − ψ_r, which is unstable for k_ψ > 0, so it is ψ_r − ψ here.
// ψ is the measured yaw. The Euler-angle bias of (6.11) is added to the commanded roll and pitch.
//
// Saturation, in this order: ‖a_d‖ ≤ max_acceleration (direction kept); the tilt of the thrust
// vector ≤ max_tilt (the horizontal part is shortened, altitude has priority); thrust within
// [min_thrust, max_thrust]; |ψ̇_d| ≤ max_yaw_rate. Each limit that acted is reported.
//
// Non-finite state or reference: no NaN ever leaves Compute; the output is the level-hover
// command (zero roll/pitch/yaw-rate, thrust g / k_t) with input_valid = false.
#pragma once

#include <Eigen/Core>

#include "controllers/types.h"

namespace sortie::controllers {

struct AccelerationControllerConfig {
  double position_gain_xy = 6.0;  // K_p for x, y, 1/s^2
  double velocity_gain_xy = 4.4;  // K_d for x, y, 1/s
  double position_gain_z = 6.0;   // K_p for z, 1/s^2
  double velocity_gain_z = 4.0;   // K_d for z, 1/s
  double yaw_gain = 1.5;          // k_ψ, 1/s
  double max_acceleration = 5.0;  // m/s^2, bound on ‖a_d‖; keep below g
  double max_tilt = 0.6;          // rad, bound on the thrust vector's angle from vertical
  double min_thrust = 5.0;        // normalised
  double max_thrust = 95.0;       // normalised
  double max_yaw_rate = 1.5;      // rad/s
  double thrust_gain = 0.2;       // initial k_t, (m/s^2) per normalised unit; > 0
  // s; not in the thesis: adds τ·jerk_r to the feed-forward of (6.1), i.e. asks for the
  // reference acceleration τ ahead, compensating the attitude loop's lag (about k_d / k_p of
  // (4.1)). 0 is (6.1) exactly.
  double jerk_feedforward_time = 0.0;
};

// Which limits acted on a command.
struct Saturation {
  bool acceleration = false;
  bool tilt = false;
  bool thrust = false;
  bool yaw_rate = false;
  bool any() const { return acceleration || tilt || thrust || yaw_rate; }
};

struct AccelerationControllerOutput {
  RpytCommand command;
  // a_d of (6.1) before any saturation, and the acceleration the command produces through (6.2)
  // (equal when nothing saturated), both in W, m/s^2.
  Eigen::Vector3d desired_acceleration = Eigen::Vector3d::Zero();
  Eigen::Vector3d commanded_acceleration = Eigen::Vector3d::Zero();
  Saturation saturation;
  bool input_valid = true;  // false: non-finite state or reference, the hover command was held
};

class AccelerationController {
 public:
  explicit AccelerationController(AccelerationControllerConfig config = {});

  AccelerationControllerOutput Compute(const QuadrotorState& state,
                                       const ReferencePoint& reference) const;

  // The level-hover command for the current thrust gain (the safe command held on bad input).
  RpytCommand HoverCommand() const;

  // k_t from ThrustGainEstimator. Returns false (and keeps the old gain) unless finite and > 0.
  bool set_thrust_gain(double thrust_gain);
  double thrust_gain() const { return thrust_gain_; }
  // (δ_φ, δ_θ) of (6.11) from EulerBiasEstimator, rad. Returns false (keeps the old) if non-finite.
  bool set_attitude_bias(const Eigen::Vector2d& roll_pitch_bias);
  const Eigen::Vector2d& attitude_bias() const { return attitude_bias_; }

  const AccelerationControllerConfig& config() const { return config_; }

 private:
  AccelerationControllerConfig config_;
  double thrust_gain_;
  Eigen::Vector2d attitude_bias_ = Eigen::Vector2d::Zero();
};

}  // namespace sortie::controllers
