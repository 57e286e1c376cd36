#include "hw/sim/dryden_turbulence.h"

#include <algorithm>
#include <cmath>

namespace sortie::hw::sim {

DrydenTurbulence::DrydenTurbulence(world::TurbulenceConfig config, std::uint64_t trial_seed)
    : config_(config), random_(trial_seed, "plant/turbulence") {
  // Start in the stationary distribution.
  for (int i = 0; i < 3; ++i) velocity_[i] = random_.Normal(0.0, config_.sigma_mps[i]);
}

const Eigen::Vector3d& DrydenTurbulence::Step(double h, double airspeed_mps) {
  const double speed = std::max(airspeed_mps, config_.min_airspeed_mps);
  const double tau = config_.length_scale_m / speed;
  const double decay = std::exp(-h / tau);
  const double spread = std::sqrt(std::max(0.0, 1.0 - decay * decay));
  for (int i = 0; i < 3; ++i) {
    velocity_[i] = velocity_[i] * decay + config_.sigma_mps[i] * spread * random_.Normal(0.0, 1.0);
  }
  return velocity_;
}

}  // namespace sortie::hw::sim
