#include "hw/sim/rotor_mixer.h"

#include <Eigen/LU>
#include <cmath>

namespace sortie::hw::sim {

RotorMixer::RotorMixer(RotorMixerConfig config) {
  const double d = config.arm_length_m / std::sqrt(2.0);
  const double k = config.torque_per_thrust_m;
  // Rotor positions (x, y) and spin signs.
  const double x[4] = {d, d, -d, -d};
  const double y[4] = {d, -d, -d, d};
  const double s[4] = {1.0, -1.0, 1.0, -1.0};
  for (int i = 0; i < 4; ++i) {
    mix_(0, i) = 1.0;
    mix_(1, i) = y[i];   // τx = Σ y_i f_i
    mix_(2, i) = -x[i];  // τy = −Σ x_i f_i
    mix_(3, i) = s[i] * k;
  }
  unmix_ = mix_.inverse();
}

Eigen::Vector4d RotorMixer::Allocate(const RotorWrench& wrench) const {
  return unmix_ *
         Eigen::Vector4d(wrench.thrust, wrench.torque.x(), wrench.torque.y(), wrench.torque.z());
}

RotorWrench RotorMixer::Combine(const Eigen::Vector4d& rotor_thrusts) const {
  const Eigen::Vector4d w = mix_ * rotor_thrusts;
  return {w[0], Eigen::Vector3d(w[1], w[2], w[3])};
}

RotorWrench RotorMixer::Apply(const RotorWrench& wrench, const Eigen::Vector4d& efficiency,
                              double max_per_rotor) const {
  const Eigen::Vector4d thrusts =
      Allocate(wrench).cwiseMax(0.0).cwiseMin(max_per_rotor).cwiseProduct(efficiency);
  return Combine(thrusts);
}

}  // namespace sortie::hw::sim
