// The second-order closed-loop quadrotor model of (4.1): rigid-body translation driven by the
// thrust gain, and an autopilot that pulls the body Euler angles ξ towards the command as a
// damped second-order system. Used as the plant in controller tests and by the simulator's
// autopilot.
//
//   ṗ = v
//   v̇ = g + a_e + k_t R(ξ) e_3 u_t                          (4.1), u_t normalised 0-100
//   ξ̈ = −k_p (ξ_m − ξ_c) − k_d ξ̇ + k_d ξ̇_c + α_e          (4.1), per axis
//
// With the RPYT interface, ξ_c = (roll command, pitch command, ψ_c) where ψ_c integrates the
// yaw-rate command (ψ̇_c = yaw_rate, the fifth row of (4.1)); ξ̇_c = (0, 0, yaw_rate), i.e. roll
// and pitch commands are treated as steps. ξ_m = ξ + (b_φ, b_θ, 0) is the attitude the autopilot's
// IMU measures: a non-zero sensor bias b makes the vehicle hold a true tilt of command − b, the
// effect the Euler-bias estimator (6.10)-(6.11) compensates. Frames and units as in types.h.
//
// Integration: classical RK4 at a fixed internal step, the command held constant over Step().
#pragma once

#include <Eigen/Core>

#include "controllers/types.h"

namespace sortie::controllers {

struct ClosedLoopQuadrotorModelConfig {
  Eigen::Vector3d attitude_stiffness{150.0, 150.0, 16.0};  // k_p per (roll, pitch, yaw), 1/s^2
  Eigen::Vector3d attitude_damping{20.0, 20.0, 8.0};       // k_d per axis, 1/s
  double thrust_gain = 0.2;                                // k_t, (m/s^2) per normalised unit
  Eigen::Vector3d external_acceleration = Eigen::Vector3d::Zero();          // a_e, W, m/s^2
  Eigen::Vector3d external_angular_acceleration = Eigen::Vector3d::Zero();  // α_e, rad/s^2
  Eigen::Vector2d attitude_sensor_bias = Eigen::Vector2d::Zero();           // (b_φ, b_θ), rad
  double max_thrust = 100.0;       // the autopilot clamps the thrust command to [0, max]
  double integration_step = 1e-3;  // s, RK4 step
};

class ClosedLoopQuadrotorModel {
 public:
  explicit ClosedLoopQuadrotorModel(ClosedLoopQuadrotorModelConfig config = {});

  // Places the vehicle; the commanded yaw starts at the state's yaw, Euler rates from ω.
  void Reset(const QuadrotorState& state);

  // Advances by duration (s) holding command. Non-finite commands are treated as the autopilot
  // would treat a lost link: level attitude, zero yaw rate, the last valid thrust.
  void Step(const RpytCommand& command, double duration);

  // The state as the vehicle reports it: true position/velocity, attitude including the sensor
  // bias, body rates ω from the true Euler rates.
  QuadrotorState state() const;
  // True Euler angles (no sensor bias).
  const Eigen::Vector3d& true_euler_angles() const { return euler_; }
  // p̈ in W at the current state and last command, m/s^2.
  Eigen::Vector3d acceleration() const;
  // The IMU's fused body acceleration: p̈ expressed in the reported body frame, R_mᵀ p̈ (gravity
  // not included), the a_b of (6.8) and a_acc of (6.10).
  Eigen::Vector3d body_acceleration() const;
  double time() const { return time_; }

  void set_thrust_gain(double thrust_gain) { config_.thrust_gain = thrust_gain; }
  void set_external_acceleration(const Eigen::Vector3d& a_e) {
    config_.external_acceleration = a_e;
  }
  const ClosedLoopQuadrotorModelConfig& config() const { return config_; }

 private:
  using Vector13d = Eigen::Matrix<double, 13, 1>;  // p, v, ξ, ξ̇, ψ_c
  Vector13d Derivative(const Vector13d& x, const RpytCommand& command) const;
  Vector13d Pack() const;
  void Unpack(const Vector13d& x);

  ClosedLoopQuadrotorModelConfig config_;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d euler_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d euler_rates_ = Eigen::Vector3d::Zero();
  double commanded_yaw_ = 0.0;
  RpytCommand last_command_;
  double time_ = 0.0;
};

}  // namespace sortie::controllers
