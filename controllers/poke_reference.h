// The poking grasp reference, thesis §6.3.4: constant in the plane of the target, sinusoidal along
// its normal, so the end effector is pushed towards the object during the first half of each
// cycle and pulled back during the second half (a misaligned vehicle gets to correct its attitude
// before the next poke instead of pressing against the object).
//
//   p(t) = p_0 + n A (1 − cos(2π t / P))
//
// p_0 is the standoff position (where the poke starts, at rest), n the unit normal of the target
// plane pointing from the vehicle towards the object, A the amplitude (m) and P the period (s):
// the vehicle oscillates with amplitude A about p_0 + A n and reaches p_0 + 2 A n at t = P/2.
// Yaw is held. All derivatives through snap are analytic. The poke starts at rest in position
// and velocity; its acceleration steps from 0 to A ω² at t = 0 (small: 0.5 m/s^2 for 5 cm, 2 s).
// World frame, m, s, rad.
#pragma once

#include <Eigen/Core>

#include "controllers/reference_trajectory.h"

namespace sortie::controllers {

struct PokeReferenceConfig {
  double amplitude = 0.05;  // m, A
  double period = 2.0;      // s, P (> 0)
  int cycles = 0;           // number of pokes; 0 pokes until replaced (Duration() = ∞)
};

class PokeReference : public ReferenceTrajectory {
 public:
  // target_normal need not be unit length; a zero or non-finite normal (or a non-positive period)
  // gives a reference that holds standoff_position (valid() is false).
  PokeReference(const Eigen::Vector3d& standoff_position, const Eigen::Vector3d& target_normal,
                double yaw, PokeReferenceConfig config = {});

  ReferencePoint Evaluate(double t) const override;
  double Duration() const override;

  bool valid() const { return valid_; }
  const Eigen::Vector3d& normal() const { return normal_; }

 private:
  Eigen::Vector3d standoff_position_;
  Eigen::Vector3d normal_ = Eigen::Vector3d::Zero();
  double yaw_;
  PokeReferenceConfig config_;
  bool valid_ = false;
};

}  // namespace sortie::controllers
