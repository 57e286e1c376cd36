// First-order exponential filter x̄_{i+1} = (1 - λ) x̄_i + λ x_i, the filter of (6.9) used for the
// thrust gain, the Euler-angle bias (6.11) and the visual-servoing marker pose.
//
// T is double or a fixed-size Eigen vector. The first accepted sample initialises the filter.
// Samples with a NaN or infinite entry are rejected (the estimate is kept and the rejection
// counted): a filter in the control loop never turns one bad sample into a NaN estimate.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <type_traits>

namespace sortie::controllers {

template <typename T>
class ExponentialFilter {
 public:
  // gain: λ in (0, 1]; 1 passes samples through, small values smooth more. Clamped into (0, 1].
  explicit ExponentialFilter(double gain) { set_gain(gain); }

  // Feeds one sample; returns true if it was accepted (finite).
  bool Update(const T& sample) {
    if (!IsFinite(sample)) {
      ++rejected_count_;
      return false;
    }
    if (!initialized_) {
      value_ = sample;
      initialized_ = true;
    } else {
      value_ = (1.0 - gain_) * value_ + gain_ * sample;  // (6.9)
    }
    return true;
  }

  // Forgets the estimate (the next sample initialises it), or sets it.
  void Reset() { initialized_ = false; }
  void Reset(const T& value) {
    value_ = value;
    initialized_ = true;
  }

  void set_gain(double gain) {
    gain_ = std::isfinite(gain) ? std::clamp(gain, kMinimumGain, 1.0) : 1.0;
  }
  double gain() const { return gain_; }
  bool initialized() const { return initialized_; }
  // Meaningful only when initialized().
  const T& value() const { return value_; }
  int rejected_count() const { return rejected_count_; }

 private:
  static constexpr double kMinimumGain = 1e-9;

  static bool IsFinite(const T& sample) {
    if constexpr (std::is_arithmetic_v<T>) {
      return std::isfinite(sample);
    } else {
      return sample.allFinite();
    }
  }

  double gain_ = 1.0;
  T value_{};
  bool initialized_ = false;
  int rejected_count_ = 0;
};

extern template class ExponentialFilter<double>;
extern template class ExponentialFilter<Eigen::Vector2d>;
extern template class ExponentialFilter<Eigen::Vector3d>;

}  // namespace sortie::controllers
