#include "controllers/exponential_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace sortie::controllers {
namespace {

TEST(ExponentialFilter, FirstSampleInitialisesThenMixesWithGain69) {
  ExponentialFilter<double> filter(0.25);
  EXPECT_FALSE(filter.initialized());
  ASSERT_TRUE(filter.Update(4.0));
  EXPECT_DOUBLE_EQ(filter.value(), 4.0);
  filter.Update(8.0);
  EXPECT_DOUBLE_EQ(filter.value(), 0.75 * 4.0 + 0.25 * 8.0);
}

TEST(ExponentialFilter, StepResponseAfterNSamplesIsOneMinusDecayToTheN) {
  ExponentialFilter<Eigen::Vector3d> filter(0.1);
  filter.Reset(Eigen::Vector3d::Zero());
  for (int i = 0; i < 20; ++i) filter.Update(Eigen::Vector3d(1.0, -2.0, 0.0));
  const double fraction = 1.0 - std::pow(0.9, 20);
  EXPECT_NEAR(filter.value().x(), fraction, 1e-12);
  EXPECT_NEAR(filter.value().y(), -2.0 * fraction, 1e-12);
}

TEST(ExponentialFilter, NonFiniteSamplesAreRejectedAndTheEstimateKept) {
  ExponentialFilter<Eigen::Vector2d> filter(0.5);
  filter.Update(Eigen::Vector2d(1.0, 1.0));
  EXPECT_FALSE(filter.Update(Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0.0)));
  EXPECT_FALSE(filter.Update(Eigen::Vector2d(0.0, std::numeric_limits<double>::infinity())));
  EXPECT_EQ(filter.rejected_count(), 2);
  EXPECT_DOUBLE_EQ(filter.value().x(), 1.0);
  ExponentialFilter<double> scalar(std::numeric_limits<double>::quiet_NaN());
  EXPECT_DOUBLE_EQ(scalar.gain(), 1.0);
  scalar.set_gain(7.0);
  EXPECT_DOUBLE_EQ(scalar.gain(), 1.0);
}

}  // namespace
}  // namespace sortie::controllers
