// The four rotors of an X quadrotor: the wrench the autopilot asks for (collective thrust along
// body z and body torques) allocated to rotor thrusts, each scaled by its efficiency and limited
// to [0, max], and the wrench those rotors really produce. Used while a propulsion fault is active
// (a degraded motor, an ESC current limit); with every efficiency 1 and no limit reached the
// wrench comes out unchanged.
//
// Geometry: rotors at ±45° on arms of `arm_length_m` (Matrice 100: 650 mm wheelbase, 0.325 m),
// numbered 0 front-left, 1 front-right, 2 rear-right, 3 rear-left, spinning alternately so that
// rotor i adds s_i k_m f_i of yaw torque, s = (+1, −1, +1, −1), k_m = 0.016 m (drag-to-thrust
// torque ratio of a 13-inch propeller, order of magnitude). Body frame x forward, y left, z up.
#pragma once

#include <Eigen/Core>

namespace sortie::hw::sim {

struct RotorMixerConfig {
  double arm_length_m = 0.325;
  double torque_per_thrust_m = 0.016;
};

struct RotorWrench {
  double thrust = 0.0;                               // N along body z
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // N m, body frame
};

class RotorMixer {
 public:
  explicit RotorMixer(RotorMixerConfig config = {});

  // Rotor thrusts (N) for a wrench, before any limit.
  Eigen::Vector4d Allocate(const RotorWrench& wrench) const;
  RotorWrench Combine(const Eigen::Vector4d& rotor_thrusts) const;
  // Allocate, clamp to [0, max_per_rotor] (what the ESCs can command), scale by `efficiency` per
  // rotor (what the degraded motors deliver), combine.
  RotorWrench Apply(const RotorWrench& wrench, const Eigen::Vector4d& efficiency,
                    double max_per_rotor) const;

 private:
  Eigen::Matrix4d mix_;    // wrench (T, τx, τy, τz) = mix_ * f
  Eigen::Matrix4d unmix_;  // its inverse
};

}  // namespace sortie::hw::sim
