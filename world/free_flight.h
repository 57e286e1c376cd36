// Analytic free flight (issue 22): the aerial manipulator's articulated rigid-body dynamics in
// generalised coordinates, integrated directly while no contact can occur, so that the Bullet
// step (its broad phase, islands and the sequential-impulse solver over twelve hinge rows) is
// skipped. world/simulation.cc decides when, and hands the state to and from Bullet.
//
// The model: the quadrotor body (link 0), the upper arm about the shoulder hinge (link 1), the
// forearm with the gripper about the elbow hinge (link 2), and optionally a payload rigidly fixed
// to the forearm (link 3: a carried package). Both hinges rotate about body +y (robot_model.h).
// Generalised velocities u = (v, w, shoulder rate, elbow rate): the body's centre-of-mass velocity
// and angular velocity in the world frame (m/s, rad/s) and the joint rates (rad/s).
//
// Dynamics: M(q) du/dt = sum_i J_i^T (F_i - m_i a_i^bias ; tau_i - I_i alpha_i^bias - w_i x I_i
// w_i), the Newton-Euler equations of each link projected on the joint space (Kane's form), with
// J_i the 6x8 Jacobian of link i's centre of mass (linear; angular) and a^bias, alpha^bias the
// velocity-product accelerations. Integrated as Bullet integrates a rigid body: semi-implicit
// (symplectic) Euler, velocities first (damping, forces, then the joint motors), then positions
// from the new velocities, the body's orientation by Bullet's quaternion exponential map.
//
// Joint motors as Bullet's hinge motor: a velocity constraint on each joint rate towards its
// target, with the motor's impulse limited to +-max_motor_impulse (N m s) per step. The two rows
// are solved exactly (a 2x2 box-constrained LCP), which is what Bullet's iterative solver
// converges to.
//
// Units SI; world frame z up. Deterministic: pure functions of their arguments.
#pragma once

#include <Eigen/Geometry>
#include <array>

namespace sortie::world {

inline constexpr int kMaxFreeFlightLinks = 4;

struct FreeFlightLink {
  double mass = 0.0;  // kg
  Eigen::Vector3d inertia_diagonal =
      Eigen::Vector3d::Zero();  // kg m^2, about the centre, own frame
  // The link's frame (origin at its centre of mass) in the body frame at shoulder = elbow = 0.
  Eigen::Isometry3d frame_at_zero = Eigen::Isometry3d::Identity();
  // 0: the body; 1: moves with the shoulder; 2: moves with the shoulder and the elbow.
  int joints = 0;
  // Bullet's damping fractions per second (btRigidBody::setDamping): each step the link's linear
  // and angular velocities are scaled by (1 - d)^dt before the forces act.
  double linear_damping = 0.0, angular_damping = 0.0;
};

struct FreeFlightModel {
  std::array<FreeFlightLink, kMaxFreeFlightLinks> links{};
  int link_count = 3;
  Eigen::Vector3d shoulder_in_body = Eigen::Vector3d::Zero();       // m, hinge point
  Eigen::Vector3d elbow_in_body_at_zero = Eigen::Vector3d::Zero();  // m, at shoulder = 0
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);       // m/s^2
};

struct FreeFlightState {
  Eigen::Isometry3d body_pose = Eigen::Isometry3d::Identity();  // body frame in the world
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();    // m/s, body centre, world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();   // rad/s, world
  Eigen::Vector2d joints = Eigen::Vector2d::Zero();             // rad, shoulder, elbow
  Eigen::Vector2d joint_rates = Eigen::Vector2d::Zero();        // rad/s
};

struct FreeFlightInput {
  Eigen::Vector3d body_force = Eigen::Vector3d::Zero();   // N, world, at the body centre
  Eigen::Vector3d body_torque = Eigen::Vector3d::Zero();  // N m, world
  Eigen::Vector2d motor_rate = Eigen::Vector2d::Zero();   // rad/s, joint-rate targets
  double max_motor_impulse = 0.0;                         // N m s per step, each joint
};

struct LinkMotion {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();      // link frame in the world
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();   // m/s, link centre, world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, world
};

struct FreeFlightStepResult {
  FreeFlightState state;                                    // after the step
  std::array<LinkMotion, kMaxFreeFlightLinks> links{};      // after the step, link_count used
  Eigen::Vector2d motor_impulse = Eigen::Vector2d::Zero();  // N m s, applied by each motor
  // The force (N, world) and torque (N m, world, about its centre) the forearm exerted on the
  // payload (link 3) over the step, as Bullet's btJointFeedback reports a fixed constraint's
  // load; zero without a payload.
  Eigen::Vector3d payload_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d payload_torque = Eigen::Vector3d::Zero();
};

// Every link's pose and velocity for a state.
std::array<LinkMotion, kMaxFreeFlightLinks> FreeFlightLinks(const FreeFlightModel& model,
                                                            const FreeFlightState& state);

// The generalised mass matrix M(q) (8x8, kg and kg m^2 blocks) at a state.
Eigen::Matrix<double, 8, 8> FreeFlightMassMatrix(const FreeFlightModel& model,
                                                 const FreeFlightState& state);

// Total linear momentum (kg m/s) and angular momentum about the world origin (kg m^2/s).
std::pair<Eigen::Vector3d, Eigen::Vector3d> FreeFlightMomentum(const FreeFlightModel& model,
                                                               const FreeFlightState& state);

// One step of dt seconds.
FreeFlightStepResult StepFreeFlight(const FreeFlightModel& model, const FreeFlightState& state,
                                    const FreeFlightInput& input, double dt);

}  // namespace sortie::world
