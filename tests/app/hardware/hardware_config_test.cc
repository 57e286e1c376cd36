#include "app/hardware/hardware_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace sortie::app {
namespace {

constexpr const char* kValid = R"(
[autopilot]
driver = "mavlink:udp://0.0.0.0:14540"
dialect = "ardupilot"
world_x_heading_deg = 90
setpoint_rate_hz = 25
signing_key_hex = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f"

[geofence]
min = [-3, -3, 0]
max = [3, 3, 2.5]

[arming]
min_battery_percent = 60
)";

std::string ErrorOf(const std::string& text) {
  try {
    ParseHardwareConfig(text, "robot.toml");
  } catch (const HardwareConfigError& error) {
    return error.what();
  }
  return "";
}

TEST(HardwareConfigTest, ReadsEveryKeyIntoTheDriverConfiguration) {
  const HardwareConfig config = ParseHardwareConfig(kValid, "robot.toml");
  EXPECT_EQ(config.endpoint.kind, hw::mavlink::EndpointAddress::Kind::kUdpListen);
  EXPECT_EQ(config.endpoint.port, 14540);
  EXPECT_EQ(config.autopilot.dialect, hw::mavlink::Dialect::kArduPilot);
  EXPECT_NEAR(config.autopilot.frames.world_x_heading, std::numbers::pi / 2.0, 1e-12);
  EXPECT_NEAR(config.autopilot.setpoint_period_s, 0.04, 1e-12);
  ASSERT_TRUE(config.link.signing_key.has_value());
  EXPECT_EQ((*config.link.signing_key)[31], 0x1f);
  EXPECT_TRUE(config.geofence.Contains({0.0, 0.0, 1.0}));
  EXPECT_FALSE(config.geofence.Contains({0.0, 0.0, 3.0}));
  EXPECT_DOUBLE_EQ(config.arming.min_battery_percent, 60.0);
  EXPECT_TRUE(config.arming.require_local_position);  // default
}

TEST(HardwareConfigTest, ShippedConfigurationsLoad) {
  for (const char* name : {"px4_sitl.toml", "ardupilot_serial.toml", "sim_vehicle.toml"}) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(
        LoadHardwareConfig(std::string(SORTIE_SOURCE_DIR) + "/missions/hardware/" + name));
  }
}

TEST(HardwareConfigTest, MistakesNameTheFileLineColumnAndKey) {
  EXPECT_EQ(ErrorOf("[geofence]\nmin=[0,0,0]\nmax=[1,1,1]\n"),
            "robot.toml:1:1: autopilot: missing required table");
  EXPECT_EQ(ErrorOf("[autopilot]\ndriver = "
                    "\"mavlink:tcp://1.2.3.4:5\"\n[geofence]\nmin=[0,0,0]\nmax=[1,1,1]\n")
                .rfind("robot.toml:2:10: autopilot.driver: endpoint 'mavlink:tcp://1.2.3.4:5': "
                       "unknown scheme",
                       0),
            0u);
  EXPECT_EQ(ErrorOf("[autopilot]\ndriver = \"mavlink:udp://0.0.0.0:14540\"\nsetpoint_rate_hz = 5\n"
                    "[geofence]\nmin=[0,0,0]\nmax=[1,1,1]\n"),
            "robot.toml:3:20: autopilot.setpoint_rate_hz: expected a number in [10, 250], found 5");
  EXPECT_THAT(ErrorOf("[autopilot]\ndriver = \"mavlink:udp://0.0.0.0:14540\"\nheartbeat = 1\n"
                      "[geofence]\nmin=[0,0,0]\nmax=[1,1,1]\n"),
              ::testing::StartsWith(
                  "robot.toml:3:13: autopilot.heartbeat: unknown key; expected one of: driver"));
  EXPECT_EQ(ErrorOf("[autopilot]\ndriver = \"mavlink:udp://0.0.0.0:14540\"\n"
                    "[geofence]\nmin=[0,0,0]\nmax=[1,-1,1]\n"),
            "robot.toml:5:5: geofence.max: expected every coordinate above geofence.min's");
  EXPECT_EQ(
      ErrorOf("[autopilot]\ndriver = \"mavlink:udp://0.0.0.0:14540\"\nsigning_key_hex = \"abc\"\n"
              "[geofence]\nmin=[0,0,0]\nmax=[1,1,1]\n"),
      "robot.toml:3:19: autopilot.signing_key_hex: expected 64 hexadecimal digits (a 32-byte key)");
  EXPECT_THAT(ErrorOf("[autopilot\n"), ::testing::StartsWith("robot.toml:1:"));
  EXPECT_THROW(LoadHardwareConfig("/nonexistent/robot.toml"), HardwareConfigError);
}

}  // namespace
}  // namespace sortie::app
