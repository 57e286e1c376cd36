#include "hw/sim/delay_line.h"

#include <gtest/gtest.h>

#include "hw/sim/wind_gust_model.h"

namespace sortie::hw::sim {
namespace {

TEST(DelayLineTest, ValueComesOutAfterTheLatency) {
  DelayLine<int> line(0.02);
  line.Push(1.0, 5);
  EXPECT_FALSE(line.Pop(1.019).has_value());
  EXPECT_EQ(line.Pop(1.020), 5);
  EXPECT_FALSE(line.Pop(2.0).has_value());
}

TEST(DelayLineTest, NewestDueValueWins) {
  DelayLine<int> line(0.01);
  line.Push(0.0, 1);
  line.Push(0.001, 2);
  line.Push(0.5, 3);
  EXPECT_EQ(line.Pop(0.1), 2);
  EXPECT_EQ(line.Pop(0.51), 3);
}

TEST(WindGustModelTest, StationaryStatisticsMatchTheConfiguration) {
  WindGustConfig config;
  config.mean_velocity_mps = Eigen::Vector3d(2.0, 0.0, 0.0);
  config.gust_std_mps = 0.8;
  config.correlation_time_s = 1.0;
  WindGustModel wind(config, 17);
  double sum = 0.0, sum_sq = 0.0, lag_product = 0.0, previous = 0.0;
  const int n = 400000;
  const double h = 0.01;
  for (int i = 0; i < n; ++i) {
    const double x = wind.Step(h).x() - 2.0;
    sum += x;
    sum_sq += x * x;
    lag_product += x * previous;
    previous = x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.03);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.8, 0.03);
  EXPECT_NEAR(lag_product / sum_sq, std::exp(-h / 1.0), 0.005);
  EXPECT_EQ(wind.Force(), config.drag_n_per_mps * wind.velocity());
}

TEST(WindGustModelTest, SameSeedSameGusts) {
  WindGustModel a(WindGustConfig{}, 3), b(WindGustConfig{}, 3);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.Step(0.001), b.Step(0.001));
}

}  // namespace
}  // namespace sortie::hw::sim
