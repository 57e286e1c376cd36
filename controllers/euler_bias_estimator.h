// Roll/pitch bias estimator, thesis §6.4.2, (6.10)-(6.11). The attitude the IMU reports differs
// by about half a degree from the tilt of the thrust vector that the measured acceleration
// implies. The thrust direction is recovered from the IMU's fused body acceleration a_acc (the
// vehicle's acceleration, gravity not included, in the body frame of the reported attitude):
//
//   a_global = R_Y(θ) R_X(φ) a_acc                              (6.10), the yaw-free world frame
//   ā = (a_global − g) / ‖a_global − g‖                         (g = (0, 0, −9.81), types.h)
//   φ_acc = asin(−ā_y),  θ_acc = atan2(ā_x, ā_z)                (6.4)-(6.5) at ψ = 0
//   δ_φ = φ − φ_acc,  δ_θ = θ − θ_acc                           (6.11)
//
// δ is exponentially filtered and clamped to ±max_bias; AccelerationController adds it to the
// commanded roll and pitch (set_attitude_bias). External forces (wind, contact) bias the
// estimate: freeze it (stop calling Update) while in contact or in strong wind.
#pragma once

#include <Eigen/Core>

#include "controllers/exponential_filter.h"

namespace sortie::controllers {

struct EulerBiasEstimatorConfig {
  double mixing_gain = 0.01;  // λ of the exponential filter
  double max_bias = 0.05;     // rad, clamp on |δ_φ|, |δ_θ|
  // Samples whose thrust acceleration ‖a_global − g‖ is below this fraction of g (free fall,
  // sensor glitch) are skipped: their direction is meaningless.
  double min_thrust_fraction = 0.5;
};

class EulerBiasEstimator {
 public:
  explicit EulerBiasEstimator(EulerBiasEstimatorConfig config = {});

  // reported_euler: (φ, θ, ψ) from the IMU, rad; body_acceleration: a_acc, m/s^2. Returns true if
  // the sample was used.
  bool Update(const Eigen::Vector3d& reported_euler, const Eigen::Vector3d& body_acceleration);

  // The roll and pitch the acceleration implies, (φ_acc, θ_acc), for one sample (rad); false if
  // the sample is unusable.
  bool AccelerationAngles(const Eigen::Vector3d& reported_euler,
                          const Eigen::Vector3d& body_acceleration,
                          Eigen::Vector2d* roll_pitch) const;

  // (δ_φ, δ_θ), rad; zero before the first sample.
  Eigen::Vector2d bias() const;
  void Reset() { filter_.Reset(); }

 private:
  EulerBiasEstimatorConfig config_;
  ExponentialFilter<Eigen::Vector2d> filter_;
};

}  // namespace sortie::controllers
