#include "hw/sim/motion_capture_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sortie::hw::sim {
namespace {

constexpr double kStep = 1e-3;

TEST(MotionCaptureModelTest, DeliversOneHundredSamplesPerSecond) {
  MotionCaptureConfig config;
  config.dropout_start_probability = 0.0;
  MotionCaptureModel model(config, 3);
  int samples = 0;
  for (int i = 0; i < 10000; ++i) {  // [0, 10) s
    if (model.Update(i * kStep, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), false)) {
      ++samples;
    }
  }
  EXPECT_EQ(samples, 1000);
  EXPECT_EQ(model.Latest()->sequence, 999u);
}

TEST(MotionCaptureModelTest, NoiseHasTheConfiguredStandardDeviation) {
  MotionCaptureConfig config;
  config.dropout_start_probability = 0.0;
  config.position_noise_m = 0.002;
  MotionCaptureModel model(config, 11);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation() = Eigen::Vector3d(1.0, -2.0, 1.5);
  double sum = 0.0, sum_sq = 0.0, angle_sq = 0.0;
  int n = 0;
  for (int i = 1; i <= 200000; ++i) {
    if (auto sample = model.Update(i * kStep, truth, Eigen::Vector3d::Zero(), false)) {
      const double e = sample->pose.translation().x() - 1.0;
      sum += e;
      sum_sq += e * e;
      const double angle = Eigen::AngleAxisd(sample->pose.linear()).angle();
      angle_sq += angle * angle;
      ++n;
    }
  }
  EXPECT_NEAR(sum / n, 0.0, 1e-4);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.002, 1e-4);
  // |n| of a 3-D isotropic normal has mean square 3 σ².
  EXPECT_NEAR(std::sqrt(angle_sq / n / 3.0), config.orientation_noise_rad, 1e-4);
}

TEST(MotionCaptureModelTest, DropoutsComeInBurstsOfTheConfiguredMeanLength) {
  MotionCaptureConfig config;
  config.dropout_start_probability = 0.01;
  config.mean_dropout_samples = 5.0;
  MotionCaptureModel model(config, 5);
  for (int i = 1; i <= 2000000; ++i) {
    model.Update(i * kStep, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), false);
  }
  // Stationary dropped fraction p L / (1 + p L) for start probability p and mean length L.
  const double expected = 0.05 / 1.05;
  EXPECT_NEAR(static_cast<double>(model.dropped_count()) / model.due_count(), expected, 0.005);
}

TEST(MotionCaptureModelTest, BlockedSystemGoesNotRespondingAfterTheTimeout) {
  MotionCaptureConfig config;
  config.dropout_start_probability = 0.0;
  MotionCaptureModel model(config, 1);
  EXPECT_EQ(model.Status(0.0).health, DriverHealth::kNotResponding);
  double t = 0.0;
  for (int i = 1; i <= 1000; ++i) {
    t = i * kStep;
    model.Update(t, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), false);
  }
  EXPECT_EQ(model.Status(t).health, DriverHealth::kOk);
  for (int i = 1001; i <= 1050; ++i) {
    t = i * kStep;
    model.Update(t, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), true);
  }
  EXPECT_EQ(model.Status(t).health, DriverHealth::kDegraded);
  for (int i = 1051; i <= 1200; ++i) {
    t = i * kStep;
    model.Update(t, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), true);
  }
  EXPECT_EQ(model.Status(t).health, DriverHealth::kNotResponding);
  EXPECT_DOUBLE_EQ(model.Status(t).last_update_s, 1.0);
}

}  // namespace
}  // namespace sortie::hw::sim
