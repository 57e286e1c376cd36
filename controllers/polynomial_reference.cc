#include "controllers/polynomial_reference.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>

namespace sortie::controllers {

namespace {

constexpr int kN = PolynomialReference::kCoefficients;
constexpr int kBoundaryOrders = 5;  // position .. snap at each end

// k! / (k - n)!, the factor of τ^(k-n) in the n-th derivative of τ^k.
double FallingFactorial(int k, int n) {
  double f = 1.0;
  for (int i = 0; i < n; ++i) f *= static_cast<double>(k - i);
  return f;
}

// Rows 0..4: derivatives 0..4 at τ = 0; rows 5..9: at τ = 1 (in τ units).
Eigen::Matrix<double, kN, kN> BoundaryMatrix() {
  Eigen::Matrix<double, kN, kN> a = Eigen::Matrix<double, kN, kN>::Zero();
  for (int n = 0; n < kBoundaryOrders; ++n) {
    a(n, n) = FallingFactorial(n, n);
    for (int k = n; k < kN; ++k) a(kBoundaryOrders + n, k) = FallingFactorial(k, n);
  }
  return a;
}

const Eigen::FullPivLU<Eigen::Matrix<double, kN, kN>>& BoundarySolver() {
  static const Eigen::FullPivLU<Eigen::Matrix<double, kN, kN>> solver(BoundaryMatrix());
  return solver;
}

// Boundary derivatives of one end in τ units: row n holds T^n d^n/dt^n of (x, y, z, yaw).
Eigen::Matrix<double, kBoundaryOrders, 4> BoundaryValues(const ReferencePoint& point, double yaw,
                                                         double duration) {
  Eigen::Matrix<double, kBoundaryOrders, 4> values =
      Eigen::Matrix<double, kBoundaryOrders, 4>::Zero();
  values.block<1, 3>(0, 0) = point.position.transpose();
  values.block<1, 3>(1, 0) = duration * point.velocity.transpose();
  values.block<1, 3>(2, 0) = std::pow(duration, 2) * point.acceleration.transpose();
  values.block<1, 3>(3, 0) = std::pow(duration, 3) * point.jerk.transpose();
  values.block<1, 3>(4, 0) = std::pow(duration, 4) * point.snap.transpose();
  values(0, 3) = yaw;
  values(1, 3) = duration * point.yaw_rate;
  return values;
}

}  // namespace

PolynomialReference::PolynomialReference(const ReferencePoint& start, const ReferencePoint& end,
                                         double duration)
    : duration_(std::isfinite(duration) && duration > 0.0
                    ? duration
                    : PolynomialReferenceConfig{}.min_duration) {
  const double end_yaw = start.yaw + WrapAngle(end.yaw - start.yaw);
  Eigen::Matrix<double, kN, 4> rhs;
  rhs.topRows<kBoundaryOrders>() = BoundaryValues(start, start.yaw, duration_);
  rhs.bottomRows<kBoundaryOrders>() = BoundaryValues(end, end_yaw, duration_);
  coefficients_ = BoundarySolver().solve(rhs);
}

PolynomialReference PolynomialReference::RestToRest(const Eigen::Vector3d& start_position,
                                                    double start_yaw,
                                                    const Eigen::Vector3d& goal_position,
                                                    double goal_yaw,
                                                    const PolynomialReferenceConfig& config) {
  ReferencePoint start, goal;
  start.position = start_position;
  start.yaw = start_yaw;
  goal.position = goal_position;
  goal.yaw = goal_yaw;
  const double duration = RestToRestDuration((goal_position - start_position).norm(),
                                             WrapAngle(goal_yaw - start_yaw), config);
  return PolynomialReference(start, goal, duration);
}

double PolynomialReference::RestToRestDuration(double distance, double yaw_change,
                                               const PolynomialReferenceConfig& config) {
  double duration = config.min_duration;
  if (config.max_speed > 0.0 && std::isfinite(distance)) {
    duration =
        std::max(duration, kRestToRestPeakSpeedFactor * std::abs(distance) / config.max_speed);
  }
  if (config.max_acceleration > 0.0 && std::isfinite(distance)) {
    duration = std::max(duration, std::sqrt(kRestToRestPeakAccelerationFactor * std::abs(distance) /
                                            config.max_acceleration));
  }
  if (config.max_yaw_rate > 0.0 && std::isfinite(yaw_change)) {
    duration =
        std::max(duration, kRestToRestPeakSpeedFactor * std::abs(yaw_change) / config.max_yaw_rate);
  }
  return duration;
}

Eigen::Vector4d PolynomialReference::Derivative(double t, int order) const {
  if (order < 0 || order > kDegree) return Eigen::Vector4d::Zero();
  const double tau = std::clamp(t / duration_, 0.0, 1.0);
  Eigen::Matrix<double, 1, kN> basis = Eigen::Matrix<double, 1, kN>::Zero();
  double power = 1.0;
  for (int k = order; k < kN; ++k) {
    basis(k) = FallingFactorial(k, order) * power;
    power *= tau;
  }
  return (basis * coefficients_).transpose() / std::pow(duration_, order);
}

ReferencePoint PolynomialReference::Evaluate(double t) const {
  const double tau = std::clamp(t / duration_, 0.0, 1.0);
  // Powers τ^0..τ^9 once; the n-th derivative row is k!/(k-n)! τ^(k-n) / T^n.
  std::array<double, kN> powers;
  powers[0] = 1.0;
  for (int k = 1; k < kN; ++k) powers[k] = powers[k - 1] * tau;
  Eigen::Matrix<double, kBoundaryOrders, kN> basis =
      Eigen::Matrix<double, kBoundaryOrders, kN>::Zero();
  const double inverse_duration = 1.0 / duration_;
  double time_scale = 1.0;
  for (int n = 0; n < kBoundaryOrders; ++n) {
    for (int k = n; k < kN; ++k) basis(n, k) = FallingFactorial(k, n) * powers[k - n] * time_scale;
    time_scale *= inverse_duration;
  }
  const Eigen::Matrix<double, kBoundaryOrders, 4> values = basis * coefficients_;
  ReferencePoint point;
  point.position = values.block<1, 3>(0, 0).transpose();
  point.velocity = values.block<1, 3>(1, 0).transpose();
  point.acceleration = values.block<1, 3>(2, 0).transpose();
  point.jerk = values.block<1, 3>(3, 0).transpose();
  point.snap = values.block<1, 3>(4, 0).transpose();
  point.yaw = values(0, 3);
  point.yaw_rate = values(1, 3);
  return point;
}

}  // namespace sortie::controllers
