// The plant's aerodynamic effects as pure functions (world/plant.h gives each model and its
// sources); world::Simulation applies them every step when world.plant enables them.
// World frame, SI units; v_air is the vehicle's velocity relative to the air (v − wind).
#pragma once

#include <Eigen/Core>

#include "world/plant.h"

namespace sortie::world {

// T_IGE / T_OGE at rotor-plane height `height` over a surface (Cheeseman-Bennett), >= 1.
double GroundEffectGain(double height, const GroundEffectConfig& config);

// −k_rd T (v_a − (v_a·z) z): rotor drag, N. `body_z` unit thrust axis.
Eigen::Vector3d RotorDragForce(double thrust, const Eigen::Vector3d& v_air,
                               const Eigen::Vector3d& body_z, const RotorDragConfig& config);

// −½ ρ C_dA |v_i| v_i per body axis, N in the world frame; `rotation` body to world.
Eigen::Vector3d BodyDragForce(const Eigen::Vector3d& v_air, const Eigen::Matrix3d& rotation,
                              const BodyDragConfig& config);

// Induced velocity at hover for thrust `thrust` (N): v_h = √(T / (2 ρ n π R²)), m/s.
double InducedVelocity(double thrust, const DownwashConfig& config);

// Jet speed (m/s) at `point`, for rotors centred at `rotor_centre` blowing along `jet_direction`
// (unit, −body z) with thrust `thrust`; 0 behind the rotor plane.
double DownwashSpeed(const Eigen::Vector3d& point, const Eigen::Vector3d& rotor_centre,
                     const Eigen::Vector3d& jet_direction, double thrust,
                     const DownwashConfig& config);

// Force on a box of full size `size` (its axes given by `box_rotation`) in a jet of speed
// `speed` along `jet_direction`: ½ ρ C_d A⊥ u², A⊥ the box's area projected across the jet.
Eigen::Vector3d DownwashForce(double speed, const Eigen::Vector3d& jet_direction,
                              const Eigen::Vector3d& size, const Eigen::Matrix3d& box_rotation,
                              const DownwashConfig& config);

}  // namespace sortie::world
