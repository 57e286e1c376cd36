// `sortie check --hardware` (issue 19): every problem of a hardware file with its place, in file
// order, across the autopilot's, the arm's, the gripper's and the camera's tables; nothing opened.
#include "app/hardware/hardware_check.h"
#include "app/hardware/hardware_config.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace sortie::app {
namespace {

class HardwareCheckTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() /
                      ("sortie_hwcheck_" + std::to_string(getpid()) + ".toml");
    std::ofstream(path) << text;
    paths_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const auto& path : paths_) std::filesystem::remove(path);
  }
  std::vector<std::filesystem::path> paths_;
};

TEST_F(HardwareCheckTest, ListsEveryProblemOfEveryTableWithItsLineInFileOrder) {
  const auto path = Write(R"([autopilot]
driver = "mavlink:udp://127.0.0.1:14540"
setpoint_rate_hz = 5
[geofence]
min = [-1, -1, 0]
max = [1, 1, 2]
[arm]
port = "/dev/does-not-exist-and-is-not-opened"
baud_rate = 12
[arm.shoulder]
id = 300
[gripper]
magnet = "laser"
[camera]
marker_length_m = 9
frobnicate = 1
)");
  const std::string f = path.string();
  std::vector<std::string> expected = {
      f + ":3:20: autopilot.setpoint_rate_hz: expected a number in [10, 250], found 5",
      f + ":9:13: arm.baud_rate: expected an integer in 9600..4500000, found 12",
      f + ":11:6: arm.shoulder.id: expected an integer in 0..252, found 300",
      f + ":13:10: gripper.magnet: expected one of \"servo\", \"autopilot_servo\", "
          "\"autopilot_relay\", found \"laser\""};
  const std::vector<std::string> problems = CheckHardwareFile(path);
  ASSERT_GE(problems.size(), expected.size() + 1);
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(problems[i], expected[i]);
  // The camera's table (with OpenCV: its two problems; without: that it cannot be checked).
  EXPECT_NE(problems[expected.size()].find(f + ":1"), std::string::npos);
  EXPECT_NE(problems[expected.size()].find("camera"), std::string::npos);
}

// Issue 19: the autopilot, geofence and arming tables report every problem too (the reader
// carries on with a default for each bad value), in file order with the [arm] table's, and
// `sortie check --hardware` exits 2 printing each of them.
TEST_F(HardwareCheckTest, EveryAutopilotGeofenceAndArmingProblemIsReportedWithItsLine) {
  const auto path = Write(R"([autopilot]
driver = "mavlink:udp://127.0.0.1:14540"
dialect = "betaflight"
setpoint_rate_hz = 5
heartbeat = 1
signing_key_hex = "abc"
[geofence]
min = [0, 0, 0]
max = [1, -1, 1]
[arming]
min_battery_percent = 150
require_local_position = "yes"
[arm]
baud_rate = 12
)");
  const std::string f = path.string();
  const std::vector<std::string> expected = {
      f + ":3:11: autopilot.dialect: expected \"px4\" or \"ardupilot\", found \"betaflight\"",
      f + ":4:20: autopilot.setpoint_rate_hz: expected a number in [10, 250], found 5",
      f + ":5:13: autopilot.heartbeat: unknown key; expected one of: driver, dialect, "
          "world_x_heading_deg, heartbeat_timeout_s, connect_timeout_s, setpoint_rate_hz, "
          "thrust_scale, signing_key_hex, system_id, takeoff_height_m, override_event",
      f + ":6:19: autopilot.signing_key_hex: expected 64 hexadecimal digits (a 32-byte key)",
      f + ":9:7: geofence.max: expected every coordinate above geofence.min's",
      f + ":11:23: arming.min_battery_percent: expected a number in [0, 100], found 150",
      f + ":12:26: arming.require_local_position: expected true or false, found a string",
      f + ":14:13: arm.baud_rate: expected an integer in 9600..4500000, found 12"};
  EXPECT_EQ(CheckHardwareFile(path), expected);

  // The run's reader throws once, listing the same problems.
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::string all;
  for (const std::string& line : expected) all += (all.empty() ? "" : "\n") + line;
  try {
    ParseHardwareConfig(text.str(), f);
    ADD_FAILURE() << "no HardwareConfigError";
  } catch (const HardwareConfigError& error) {
    EXPECT_EQ(error.what(), all);
  }

  const std::string sortie = std::string(SORTIE_BINARY_DIR) + "/sortie";
  if (!std::filesystem::exists(sortie)) GTEST_SKIP() << "the sortie executable is not built";
  const std::string err = f + ".stderr";
  paths_.push_back(err);
  std::vector<std::string> args = {sortie, "check", "--hardware", f};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  int status = -1;
  ASSERT_EQ(posix_spawn(&pid, sortie.c_str(), &actions, nullptr, argv.data(), nullptr), 0);
  posix_spawn_file_actions_destroy(&actions);
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream printed(err);
  std::stringstream printed_text;
  printed_text << printed.rdbuf();
  EXPECT_EQ(printed_text.str(), all + "\n");
}

TEST_F(HardwareCheckTest, AGoodFileHasNoProblemAndATomlErrorIsOneWithItsPlace) {
  EXPECT_TRUE(CheckHardwareFile(Write("[autopilot]\ndriver = \"mavlink:udp://0.0.0.0:14540\"\n"
                                      "[geofence]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n[arm]\n"
                                      "[gripper]\nmagnet = \"servo\"\n"))
                  .empty());
  const auto broken = Write("[autopilot\n");
  const std::vector<std::string> problems = CheckHardwareFile(broken);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].rfind(broken.string() + ":1:", 0), 0u) << problems[0];
  EXPECT_EQ(
      CheckHardwareFile("/nonexistent/robot.toml"),
      std::vector<std::string>{"/nonexistent/robot.toml: cannot read the hardware configuration"});
}

TEST_F(HardwareCheckTest, TheShippedHardwareFilesAreGood) {
  for (const char* name : {"px4_sitl.toml", "ardupilot_serial.toml", "sim_vehicle.toml"}) {
    const auto problems =
        CheckHardwareFile(std::string(SORTIE_SOURCE_DIR) + "/missions/hardware/" + name);
    EXPECT_TRUE(problems.empty()) << name << ": " << problems.front();
  }
}

}  // namespace
}  // namespace sortie::app
