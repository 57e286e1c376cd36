// The one finite-difference helper for derivative checks in tests/controllers (polynomial
// derivatives, Jacobians, MPC/DDP dynamics and cost gradients). Central differences, O(h^2).
//
//   EXPECT_TRUE(MatricesNear(analytic, NumericalJacobian(f, x), 1e-6));
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

namespace sortie::controllers::testing {

inline constexpr double kDefaultStep = 1e-6;

// d/dt f(t) by central differences, for a vector-valued function of a scalar.
inline Eigen::VectorXd NumericalDerivative(const std::function<Eigen::VectorXd(double)>& f,
                                           double t, double step = kDefaultStep) {
  return (f(t + step) - f(t - step)) / (2.0 * step);
}

// d/dt f(t) for a scalar function of a scalar.
inline double NumericalDerivative(const std::function<double(double)>& f, double t,
                                  double step = kDefaultStep) {
  return (f(t + step) - f(t - step)) / (2.0 * step);
}

// J(i, j) = ∂f_i/∂x_j at x by central differences (f: R^n -> R^m, J is m x n).
inline Eigen::MatrixXd NumericalJacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    double step = kDefaultStep) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd jacobian(f0.size(), x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd plus = x, minus = x;
    plus(j) += step;
    minus(j) -= step;
    jacobian.col(j) = (f(plus) - f(minus)) / (2.0 * step);
  }
  return jacobian;
}

// Gradient of a scalar function (as a column vector).
inline Eigen::VectorXd NumericalGradient(const std::function<double(const Eigen::VectorXd&)>& f,
                                         const Eigen::VectorXd& x, double step = kDefaultStep) {
  Eigen::VectorXd gradient(x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd plus = x, minus = x;
    plus(j) += step;
    minus(j) -= step;
    gradient(j) = (f(plus) - f(minus)) / (2.0 * step);
  }
  return gradient;
}

// Element-wise |a - b| <= tolerance * max(1, |b|), with the worst entry in the failure message.
inline ::testing::AssertionResult MatricesNear(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                               double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "size " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  }
  double worst = 0.0;
  Eigen::Index worst_row = 0, worst_col = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double error = std::abs(a(i, j) - b(i, j)) / std::max(1.0, std::abs(b(i, j)));
      if (!(error <= worst) || !std::isfinite(error)) {
        worst = std::isfinite(error) ? error : std::numeric_limits<double>::infinity();
        worst_row = i;
        worst_col = j;
      }
    }
  }
  if (worst <= tolerance) return ::testing::AssertionSuccess();
  std::ostringstream message;
  message << "entry (" << worst_row << ", " << worst_col << "): " << a(worst_row, worst_col)
          << " vs " << b(worst_row, worst_col) << ", relative error " << worst << " > " << tolerance
          << "\nfirst:\n"
          << a << "\nsecond:\n"
          << b;
  return ::testing::AssertionFailure() << message.str();
}

}  // namespace sortie::controllers::testing
