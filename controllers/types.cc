#include "controllers/types.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sortie::controllers {

std::string_view ToString(ControllerStatus status) {
  switch (status) {
    case ControllerStatus::kInactive:
      return "inactive";
    case ControllerStatus::kActive:
      return "active";
    case ControllerStatus::kConverged:
      return "converged";
    case ControllerStatus::kCritical:
      return "critical";
  }
  return "unknown";
}

std::string_view ToString(CriticalReason reason) {
  switch (reason) {
    case CriticalReason::kNone:
      return "none";
    case CriticalReason::kNonFiniteInput:
      return "non-finite input";
    case CriticalReason::kDiverging:
      return "diverging";
    case CriticalReason::kSaturatedTooLong:
      return "saturated too long";
    case CriticalReason::kNoStateEstimate:
      return "no state estimate";
  }
  return "unknown";
}

Eigen::Matrix3d RotationFromEuler(const Eigen::Vector3d& euler) {
  return (Eigen::AngleAxisd(euler.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(euler.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(euler.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d EulerFromRotation(const Eigen::Matrix3d& rotation) {
  const double pitch = std::asin(std::clamp(-rotation(2, 0), -1.0, 1.0));
  const double roll = std::atan2(rotation(2, 1), rotation(2, 2));
  const double yaw = std::atan2(rotation(1, 0), rotation(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Vector3d BodyRatesFromEulerRates(const Eigen::Vector3d& euler,
                                        const Eigen::Vector3d& euler_rates) {
  const double sr = std::sin(euler.x()), cr = std::cos(euler.x());
  const double sp = std::sin(euler.y()), cp = std::cos(euler.y());
  Eigen::Matrix3d w;
  w << 1.0, 0.0, -sp,    //
      0.0, cr, sr * cp,  //
      0.0, -sr, cr * cp;
  return w * euler_rates;
}

Eigen::Vector3d EulerRatesFromBodyRates(const Eigen::Vector3d& euler,
                                        const Eigen::Vector3d& body_rates) {
  const double sr = std::sin(euler.x()), cr = std::cos(euler.x());
  const double tp = std::tan(euler.y()), cp = std::cos(euler.y());
  Eigen::Matrix3d w_inverse;
  w_inverse << 1.0, sr * tp, cr * tp,  //
      0.0, cr, -sr,                    //
      0.0, sr / cp, cr / cp;
  return w_inverse * body_rates;
}

double WrapAngle(double angle) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(angle + std::numbers::pi, kTwoPi);
  if (wrapped <= 0.0) wrapped += kTwoPi;
  return wrapped - std::numbers::pi;
}

bool AllFinite(const QuadrotorState& state) {
  return state.position.allFinite() && state.velocity.allFinite() &&
         state.euler_angles.allFinite() && state.angular_velocity.allFinite();
}

bool AllFinite(const ReferencePoint& reference) {
  return reference.position.allFinite() && reference.velocity.allFinite() &&
         reference.acceleration.allFinite() && reference.jerk.allFinite() &&
         reference.snap.allFinite() && std::isfinite(reference.yaw) &&
         std::isfinite(reference.yaw_rate);
}

bool AllFinite(const RpytCommand& command) {
  return std::isfinite(command.roll) && std::isfinite(command.pitch) &&
         std::isfinite(command.yaw_rate) && std::isfinite(command.thrust);
}

}  // namespace sortie::controllers
