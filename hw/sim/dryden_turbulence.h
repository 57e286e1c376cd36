// Dryden turbulence (MIL-HDBK-1797): the wind as a Gauss-Markov process per world axis with
// standard deviation σ_i and correlation time L / V (the first-order longitudinal Dryden filter
// H(s) = σ √(2L / πV) / (1 + (L/V) s), used on every axis), V the airspeed, at least V_min, so
// that a hovering vehicle still sees eddies of the room's scale pass. Sampled exactly for any
// step h: w ← w e^{−h/τ} + σ √(1 − e^{−2h/τ}) n, n ~ N(0, I). Parameters: world/plant.h
// TurbulenceConfig. World frame, m/s.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "hw/sim/random_stream.h"
#include "world/plant.h"

namespace sortie::hw::sim {

class DrydenTurbulence {
 public:
  DrydenTurbulence(world::TurbulenceConfig config, std::uint64_t trial_seed);

  // Advances by h (s) at airspeed `airspeed_mps` and returns the wind velocity.
  const Eigen::Vector3d& Step(double h, double airspeed_mps);
  const Eigen::Vector3d& velocity() const { return velocity_; }

 private:
  world::TurbulenceConfig config_;
  RandomStream random_;
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
};

}  // namespace sortie::hw::sim
