// Wind gusts: the wind velocity is an Ornstein-Uhlenbeck process around a mean,
//   w(t + h) = μ + (w(t) − μ) e^{−h/τ} + σ √(1 − e^{−2h/τ}) n,  n ~ N(0, I),
// sampled exactly for any step h, so its stationary standard deviation is σ per axis and its
// correlation time τ. The force on the vehicle is drag · w (world frame, N): an additive
// disturbance, zero when the model is off, that the controllers see as the a_e of (4.1).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "hw/sim/random_stream.h"

namespace sortie::hw::sim {

struct WindGustConfig {
  Eigen::Vector3d mean_velocity_mps{1.5, 0.0, 0.0};
  double gust_std_mps = 1.0;
  double correlation_time_s = 2.0;
  double drag_n_per_mps = 0.4;
};

class WindGustModel {
 public:
  WindGustModel(WindGustConfig config, std::uint64_t seed);

  // Advances by h (s) and returns the new wind velocity (W, m/s).
  const Eigen::Vector3d& Step(double h);
  Eigen::Vector3d Force() const { return config_.drag_n_per_mps * velocity_; }
  const Eigen::Vector3d& velocity() const { return velocity_; }

 private:
  WindGustConfig config_;
  RandomStream random_;
  Eigen::Vector3d velocity_;
};

}  // namespace sortie::hw::sim
