// The autopilot's attitude loop as the second-order closed-loop model of (4.1): each Euler angle
// is pulled towards its command as a damped second-order system,
//
//   ξ̈ = −k_p (ξ − ξ_c) − k_d (ξ̇ − ξ̇_c) − k_i ∫(ξ − ξ_c) dt           (4.1) plus an integral
//
// with ξ_c = (roll, pitch, ψ_c), ψ_c integrating the yaw-rate command and ξ̇_c = (0, 0, ψ̇_cmd),
// exactly as controllers::ClosedLoopQuadrotorModel (whose gains are the defaults here). The
// integral term is the "I" of the autopilot's PID [65]: it rejects slow disturbance torques (the
// arm's weight ahead of the centre of mass) that (4.1) lumps into α_e; it is slow (closed-loop
// pole near −0.7 1/s) and zero in the absence of such torques.
//
// BodyTorque() turns the desired ξ̈ into the body torque that produces it on a rigid body with
// diagonal inertia I: τ = I ω̇ + ω × I ω, ω̇ = W(ξ) ξ̈ + Ẇ(ξ, ξ̇) ξ̇ (ω = W ξ̇, ZYX Euler).
// Frames and units as controllers/types.h: rad, rad/s, N m in the body frame.
#pragma once

#include <Eigen/Core>

#include "controllers/closed_loop_quadrotor_model.h"

namespace sortie::hw::sim {

struct AttitudeLoopConfig {
  // k_p per (roll, pitch, yaw), 1/s^2, and k_d, 1/s: the closed-loop model's, so that the
  // controllers' plant model and the simulator agree.
  Eigen::Vector3d stiffness = controllers::ClosedLoopQuadrotorModelConfig{}.attitude_stiffness;
  Eigen::Vector3d damping = controllers::ClosedLoopQuadrotorModelConfig{}.attitude_damping;
  Eigen::Vector3d integral{100.0, 100.0, 0.0};  // k_i, 1/s^3
  double integral_limit = 0.2;                  // |∫(ξ − ξ_c) dt| per axis, rad s
  double max_tilt = 0.6;                        // rad, roll and pitch commands clamped to it
  double max_yaw_rate = 2.0;                    // rad/s
};

class AttitudeLoop {
 public:
  explicit AttitudeLoop(AttitudeLoopConfig config = {});

  // Starts from the current attitude: ψ_c = yaw, integral cleared.
  void Reset(double yaw);

  // ξ̈ for the current Euler angles and rates and an RPYT attitude command; advances ψ_c and the
  // integral by dt (s).
  Eigen::Vector3d Update(const Eigen::Vector3d& euler, const Eigen::Vector3d& euler_rates,
                         double roll_command, double pitch_command, double yaw_rate_command,
                         double dt);

  double commanded_yaw() const { return commanded_yaw_; }
  const AttitudeLoopConfig& config() const { return config_; }

  // τ (body frame, N m) giving Euler accelerations `euler_accelerations`.
  static Eigen::Vector3d BodyTorque(const Eigen::Vector3d& inertia_diagonal,
                                    const Eigen::Vector3d& euler,
                                    const Eigen::Vector3d& euler_rates,
                                    const Eigen::Vector3d& euler_accelerations);

 private:
  AttitudeLoopConfig config_;
  double commanded_yaw_ = 0.0;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
};

}  // namespace sortie::hw::sim
