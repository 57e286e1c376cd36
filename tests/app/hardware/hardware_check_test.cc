// `sortie check --hardware` (issue 19): every problem of a hardware file with its place, in file
// order, across the autopilot's, the arm's, the gripper's and the camera's tables; nothing opened.
#include "app/hardware/hardware_check.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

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
