#include "app/hardware/hardware_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#ifndef SORTIE_TEST_HAVE_CAMERA
#define SORTIE_TEST_HAVE_CAMERA 0
#endif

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

// Issues 18 and 19: the override event, and [arm] / [gripper] in the same file, read by the
// DYNAMIXEL configuration's reader with its located problems.
TEST(HardwareConfigTest, ReadsTheOverrideEventAndTheArmAndGripperTables) {
  const HardwareConfig config = ParseHardwareConfig(std::string(kValid) + R"(
[arm]
port = "/dev/ttyUSB1"
baud_rate = 1000000
[arm.shoulder]
id = 7
[gripper]
servo_id = 9
contact_servo_id = 9
)",
                                                    "robot.toml");
  EXPECT_TRUE(config.override_event.empty());
  EXPECT_TRUE(config.has_arm);
  EXPECT_TRUE(config.has_gripper);
  ASSERT_TRUE(config.arm_gripper.has_value());
  EXPECT_EQ(config.arm_gripper->arm.port, "/dev/ttyUSB1");
  EXPECT_EQ(config.arm_gripper->arm.baud_rate, 1000000u);
  EXPECT_EQ(config.arm_gripper->arm.joints[0].id, 7);
  EXPECT_EQ(config.arm_gripper->gripper.servo_id, 9);

  std::string with_event = kValid;
  with_event.insert(with_event.find("\n[geofence]"), "override_event = \"ManualOverride\"\n");
  EXPECT_EQ(ParseHardwareConfig(with_event, "robot.toml").override_event, "ManualOverride");
  EXPECT_FALSE(ParseHardwareConfig(kValid, "robot.toml").arm_gripper.has_value());
}

TEST(HardwareConfigTest, AnArmProblemIsAnErrorWithItsLine) {
  const std::string error = ErrorOf(std::string(kValid) + "[arm.shoulder]\nid = 300\n");
  EXPECT_THAT(error, ::testing::StartsWith("robot.toml:16:6: arm.shoulder.id: "));
}

// Issue 18: [camera] source = "mavlink" is the camera path over the autopilot's link; its mounting
// and timeouts come from the same table (hw/camera/camera_config.h).
TEST(HardwareConfigTest, ReadsTheCameraTableWithTheMavlinkSource) {
  if (!SORTIE_TEST_HAVE_CAMERA) GTEST_SKIP() << "built without OpenCV: [camera] is not read";
  const HardwareConfig config = ParseHardwareConfig(
      std::string(kValid) +
          "[camera]\nsource = \"mavlink\"\nframe_timeout_s = 0.25\nforget_after_s = 2.0\n"
          "camera_in_body_xyz_m = [0.1, 0.0, -0.05]\n",
      "robot.toml");
  ASSERT_TRUE(config.camera.has_value());
  EXPECT_EQ(config.camera->source, "mavlink");
  EXPECT_DOUBLE_EQ(config.camera->frame_timeout_s, 0.25);
  EXPECT_DOUBLE_EQ(config.camera->forget_after_s, 2.0);
  EXPECT_NEAR(config.camera->camera_in_body.translation().z(), -0.05, 1e-12);
  const std::string error =
      ErrorOf(std::string(kValid) + "[camera]\nsource = \"mavlink\"\nfps = 30\n");
  EXPECT_THAT(error, ::testing::HasSubstr("robot.toml:17:"));
  EXPECT_THAT(error, ::testing::HasSubstr("camera.fps: unknown key"));
}

}  // namespace
}  // namespace sortie::app
