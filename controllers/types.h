// Value types shared by every controller, reference generator and estimator in controllers/
// (and by the MPC and the hardware interfaces, which speak these types).
//
// Conventions, everywhere in controllers/:
//   * World frame W: inertial, z up (ENU-like), metres, seconds, radians.
//   * Body frame B: x forward, y left, z up along the rotors' thrust axis.
//   * Attitude: ZYX Euler angles (roll φ, pitch θ, yaw ψ), R = R_Z(ψ) R_Y(θ) R_X(φ) maps body
//     vectors to world vectors, as in (4.1) and (6.2).
//   * Gravity g = (0, 0, -9.81) m/s^2 in W.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string_view>

namespace sortie::controllers {

inline constexpr double kGravity = 9.81;  // m/s^2, magnitude of g
inline const Eigen::Vector3d kGravityVector{0.0, 0.0, -kGravity};

// The state the autopilot and the motion-capture system report.
struct QuadrotorState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          // W, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // W, m/s
  Eigen::Vector3d euler_angles = Eigen::Vector3d::Zero();      // (roll, pitch, yaw), rad, ZYX
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // ω in B, rad/s

  double roll() const { return euler_angles.x(); }
  double pitch() const { return euler_angles.y(); }
  double yaw() const { return euler_angles.z(); }
};

// The autopilot's command interface (§6.3.1): attitude angles, a yaw rate and a normalised thrust.
struct RpytCommand {
  double roll = 0.0;      // rad, desired φ_d
  double pitch = 0.0;     // rad, desired θ_d
  double yaw_rate = 0.0;  // rad/s, desired ψ̇_d
  double thrust = 0.0;    // normalised 0-100; metric thrust acceleration is thrust_gain * thrust
};

// One sample of a reference trajectory for the position tracker (§6.3.3). Derivatives are
// time derivatives of position in W; a reference generator fills all of them.
struct ReferencePoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // m/s^2, the feed-forward of (6.1)
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();          // m/s^3
  Eigen::Vector3d snap = Eigen::Vector3d::Zero();          // m/s^4
  double yaw = 0.0;                                        // rad, ψ_r
  double yaw_rate = 0.0;                                   // rad/s, ψ̇_r
};

// What a controller tells the state machine (the signals internal actions such as
// `while converged() => Completed` read).
enum class ControllerStatus {
  kInactive,   // not running (no reference, or aborted)
  kActive,     // tracking, not yet within the tolerances
  kConverged,  // reference finished and state within the position/velocity/yaw tolerances
  kCritical,   // diverging, saturated too long or fed non-finite input: the mission must react
};

// Why a controller is critical (kNone otherwise).
enum class CriticalReason {
  kNone,
  kNonFiniteInput,    // NaN or Inf in the state, the reference or a parameter
  kDiverging,         // tracking error above the divergence bound for too long
  kSaturatedTooLong,  // a command limit held continuously for too long
  kNoStateEstimate    // the state estimate went stale (its sensor stopped): nothing to fly on
};

std::string_view ToString(ControllerStatus status);
std::string_view ToString(CriticalReason reason);

// R = R_Z(ψ) R_Y(θ) R_X(φ) for euler = (φ, θ, ψ).
Eigen::Matrix3d RotationFromEuler(const Eigen::Vector3d& euler);
// Inverse of RotationFromEuler, pitch in [-π/2, π/2].
Eigen::Vector3d EulerFromRotation(const Eigen::Matrix3d& rotation);
// ω_B = W(φ, θ) ξ̇ for ZYX Euler angles, and its inverse (singular at θ = ±π/2).
Eigen::Vector3d BodyRatesFromEulerRates(const Eigen::Vector3d& euler,
                                        const Eigen::Vector3d& euler_rates);
Eigen::Vector3d EulerRatesFromBodyRates(const Eigen::Vector3d& euler,
                                        const Eigen::Vector3d& body_rates);
// Angle wrapped to (-π, π].
double WrapAngle(double angle);

bool AllFinite(const QuadrotorState& state);
bool AllFinite(const ReferencePoint& reference);
bool AllFinite(const RpytCommand& command);

}  // namespace sortie::controllers
