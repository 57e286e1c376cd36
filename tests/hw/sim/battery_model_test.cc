#include "hw/sim/battery_model.h"

#include <gtest/gtest.h>

namespace sortie::hw::sim {
namespace {

TEST(BatteryModelTest, HoverDrainsTheBatteryInAboutEighteenMinutes) {
  BatteryModel battery;
  const double hover_command = ThrustModel().HoverCommand(100.0, 2.59, 9.81);
  double t = 0.0;
  while (battery.percent() > 0.0 && t < 3600.0) {
    battery.Drain(0.1, hover_command);
    t += 0.1;
  }
  EXPECT_GT(t, 15.0 * 60.0);
  EXPECT_LT(t, 22.0 * 60.0);
}

TEST(BatteryModelTest, DrainGrowsWithThrustAndNeverGoesNegative) {
  BatteryModel idle, full;
  idle.Drain(10.0, 0.0);
  full.Drain(10.0, 100.0);
  EXPECT_GT(idle.percent(), full.percent());
  full.Sag(500.0);
  EXPECT_EQ(full.percent(), 0.0);
}

TEST(ThrustModelTest, ThrustGainFallsWithTheBatteryAndWithPayload) {
  const ThrustModel thrust;
  const double mass = 2.59;
  EXPECT_NEAR(thrust.ThrustGain(100.0, mass), 0.52 / mass, 1e-12);  // (6.7)
  EXPECT_NEAR(thrust.ThrustGain(0.0, mass), 0.85 * 0.52 / mass, 1e-12);
  EXPECT_GT(thrust.ThrustGain(80.0, mass), thrust.ThrustGain(40.0, mass));
  // A 150 g package lowers k_t by m / (m + 0.15): Figure 6.5's negative jump on a pick.
  EXPECT_NEAR(thrust.ThrustGain(80.0, mass + 0.15) / thrust.ThrustGain(80.0, mass),
              mass / (mass + 0.15), 1e-12);
  EXPECT_NEAR(thrust.HoverCommand(100.0, mass, 9.81) * thrust.ThrustGain(100.0, mass), 9.81, 1e-12);
}

TEST(ThrustModelTest, CommandIsClampedToTheNormalisedRange) {
  const ThrustModel thrust;
  EXPECT_DOUBLE_EQ(thrust.Force(150.0, 100.0), thrust.Force(100.0, 100.0));
  EXPECT_DOUBLE_EQ(thrust.Force(-5.0, 100.0), 0.0);
}

}  // namespace
}  // namespace sortie::hw::sim
