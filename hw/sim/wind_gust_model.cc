#include "hw/sim/wind_gust_model.h"

#include <cmath>

namespace sortie::hw::sim {

WindGustModel::WindGustModel(WindGustConfig config, std::uint64_t seed)
    : config_(config), random_(seed, "wind"), velocity_(config.mean_velocity_mps) {
  // Start from the stationary distribution, not from the mean.
  for (int i = 0; i < 3; ++i) velocity_[i] += config_.gust_std_mps * random_.Normal();
}

const Eigen::Vector3d& WindGustModel::Step(double h) {
  if (!(h > 0.0)) return velocity_;
  const double decay = std::exp(-h / config_.correlation_time_s);
  const double spread = config_.gust_std_mps * std::sqrt(1.0 - decay * decay);
  for (int i = 0; i < 3; ++i) {
    velocity_[i] = config_.mean_velocity_mps[i] +
                   (velocity_[i] - config_.mean_velocity_mps[i]) * decay +
                   spread * random_.Normal();
  }
  return velocity_;
}

}  // namespace sortie::hw::sim
