// Degree-9 polynomial reference per axis (x, y, z, yaw), thesis §6.3.3. Ten coefficients per
// axis are fixed by ten boundary conditions, position through snap (4th derivative) at both ends,
// so the reference and its derivatives up to 4th order are continuous. From rest to rest all
// derivatives at the ends are zero; the general form also starts from a moving reference (used
// when visual servoing re-plans mid-flight without a jump in velocity or acceleration).
//
// Time is normalised, τ = t / T, so the 10 x 10 boundary-condition system is the same for every
// trajectory and well conditioned; it is solved once with a full-pivoting LU.
// Units: m, s, rad, world frame (types.h).
#pragma once

#include <Eigen/Core>

#include "controllers/reference_trajectory.h"

namespace sortie::controllers {

struct PolynomialReferenceConfig {
  double max_speed = 1.0;     // m/s, peak speed of a rest-to-rest move
  double max_yaw_rate = 0.8;  // rad/s, peak yaw rate
  double min_duration = 1.0;  // s, lower bound on T (short moves are not snapped)
  // m/s^2, peak acceleration of a rest-to-rest move: short moves at max_speed would otherwise
  // ask for accelerations (and attitude changes) the autopilot lags behind. ≤ 0 disables it.
  double max_acceleration = 1.0;
};

class PolynomialReference : public ReferenceTrajectory {
 public:
  static constexpr int kDegree = 9;
  static constexpr int kCoefficients = kDegree + 1;
  // Peak of dp/dτ for the rest-to-rest polynomial over a unit distance: 630/256 at τ = 1/2.
  static constexpr double kRestToRestPeakSpeedFactor = 630.0 / 256.0;
  // Peak of d²p/dτ² over a unit distance: 2520 y³ √(1 − 4y) at y = τ(1 − τ) = 3/14, i.e.
  // 2520 (3/14)³ / √7, at τ = 0.311.
  static constexpr double kRestToRestPeakAccelerationFactor = 9.371976218476979;
  // Coefficients in τ, one column per axis (x, y, z, yaw).
  using Coefficients = Eigen::Matrix<double, kCoefficients, 4>;

  // From start to end in duration (s, > 0; non-positive or non-finite values become
  // min_duration of the default config). Position, velocity, acceleration, jerk and snap at both
  // ends are matched; yaw and yaw rate too, with zero yaw acceleration, jerk and snap. The end
  // yaw is taken the short way round from the start yaw.
  PolynomialReference(const ReferencePoint& start, const ReferencePoint& end, double duration);

  // Rest to rest, duration from RestToRestDuration.
  static PolynomialReference RestToRest(const Eigen::Vector3d& start_position, double start_yaw,
                                        const Eigen::Vector3d& goal_position, double goal_yaw,
                                        const PolynomialReferenceConfig& config = {});

  // max(min_duration, kRestToRestPeakSpeedFactor * distance / max_speed,
  //     √(kRestToRestPeakAccelerationFactor * distance / max_acceleration), same for yaw rate):
  // the shortest duration whose peak speed, acceleration and yaw rate stay within the limits.
  static double RestToRestDuration(double distance, double yaw_change,
                                   const PolynomialReferenceConfig& config = {});

  ReferencePoint Evaluate(double t) const override;
  double Duration() const override { return duration_; }

  // d^order/dt^order of (x, y, z, yaw) at t (clamped to [0, T]), order 0..9.
  Eigen::Vector4d Derivative(double t, int order) const;
  const Coefficients& coefficients() const { return coefficients_; }

 private:
  double duration_;
  Coefficients coefficients_;
};

}  // namespace sortie::controllers
