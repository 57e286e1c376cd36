// The [arm] and [gripper] tables of the hardware file: values read into the driver's
// configuration, and every bad or unknown key reported with its line, without opening a device.
#include "hw/dynamixel/dynamixel_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace sortie::hw::dynamixel {
namespace {

TEST(DynamixelConfigTest, ReadsTheArmAndGripperTables) {
  std::vector<ConfigProblem> problems;
  const ArmGripperConfig config = ParseArmGripperConfig(
      "[autopilot]\n"  // another driver's table: not ours to judge
      "port = \"udp:14550\"\n"
      "[arm]\n"
      "port = \"/dev/ttyUSB1\"\n"
      "baud_rate = 1000000\n"
      "response_timeout_ms = 10\n"
      "[arm.shoulder]\n"
      "id = 11\n"
      "direction = -1\n"
      "min_angle_rad = -1.0\n"
      "max_angle_rad = 1.2\n"
      "[arm.elbow]\n"
      "id = 12\n"
      "max_velocity_rad_s = 1.5\n"
      "[arm.poses]\n"
      "folded = [-0.5, -0.9]\n"
      "[gripper]\n"
      "magnet = \"autopilot_servo\"\n"
      "autopilot_servo_channel = 10\n"
      "contact = \"autopilot\"\n",
      problems);
  ASSERT_TRUE(problems.empty()) << problems[0].message;
  EXPECT_EQ(config.arm.port, "/dev/ttyUSB1");
  EXPECT_EQ(config.arm.baud_rate, 1000000u);
  EXPECT_EQ(config.arm.response_timeout, std::chrono::milliseconds(10));
  EXPECT_EQ(config.arm.joints[0].id, 11);
  EXPECT_EQ(config.arm.joints[0].direction, -1);
  EXPECT_EQ(config.arm.joints[0].max_angle_rad, 1.2);
  EXPECT_EQ(config.arm.joints[1].id, 12);
  EXPECT_EQ(config.arm.joints[1].max_velocity_rad_s, 1.5);
  EXPECT_EQ(config.arm.folded, JointVector(-0.5, -0.9));
  EXPECT_EQ(config.gripper.magnet, MagnetOutput::kAutopilotServo);
  EXPECT_EQ(config.gripper.autopilot_servo_channel, 10);
  EXPECT_EQ(config.gripper.contact, ContactInput::kAutopilot);
}

TEST(DynamixelConfigTest, ReportsEveryProblemWithItsLineInFileOrder) {
  std::vector<ConfigProblem> problems;
  ParseArmGripperConfig(
      "[arm]\n"
      "baud_rate = \"fast\"\n"  // 2
      "servo_count = 2\n"       // 3 unknown
      "[arm.shoulder]\n"
      "id = 300\n"  // 5
      "min_angle_rad = 1.0\n"
      "max_angle_rad = 0.5\n"  // 7 min >= max
      "[arm.poses]\n"
      "extended = [0.5]\n"  // 9
      "[gripper]\n"
      "magnet = \"glue\"\n"  // 11
      "contact_port = 4\n",  // 12
      problems);
  ASSERT_EQ(problems.size(), 7u);
  EXPECT_EQ(problems[0].line, 2);
  EXPECT_EQ(problems[0].message,
            "arm.baud_rate: expected an integer in 9600..4500000, found a string");
  EXPECT_EQ(problems[1].line, 3);
  EXPECT_EQ(problems[1].message, "arm.servo_count: unknown key");
  EXPECT_EQ(problems[2].line, 5);
  EXPECT_EQ(problems[2].message, "arm.shoulder.id: expected an integer in 0..252, found 300");
  EXPECT_EQ(problems[3].line, 7);
  EXPECT_EQ(problems[3].message, "arm.shoulder.max_angle_rad: must be greater than min_angle_rad");
  EXPECT_EQ(problems[4].line, 9);
  EXPECT_EQ(problems[4].message,
            "arm.poses.extended: expected [shoulder, elbow] in rad, found an array of 1");
  EXPECT_EQ(problems[5].line, 11);
  EXPECT_EQ(problems[5].message,
            "gripper.magnet: expected one of \"servo\", \"autopilot_servo\", \"autopilot_relay\", "
            "found \"glue\"");
  EXPECT_EQ(problems[6].line, 12);
  EXPECT_EQ(problems[6].message, "gripper.contact_port: expected an integer in 1..3, found 4");
}

TEST(DynamixelConfigTest, ATomlSyntaxErrorIsOneProblemWithItsLine) {
  std::vector<ConfigProblem> problems;
  ParseArmGripperConfig("[arm]\nport = \"/dev/ttyUSB0\n", problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].line, 2);
  EXPECT_NE(problems[0].message.find("TOML syntax"), std::string::npos);
}

TEST(DynamixelConfigTest, CrossKeyChecksCatchSharedIdsAndPosesOutsideTheLimits) {
  std::vector<ConfigProblem> problems;
  ParseArmGripperConfig(
      "[arm.shoulder]\nid = 4\n[arm.elbow]\nid = 4\n[arm.poses]\nfolded = [2.0, 0.0]\n"
      "[gripper]\nservo_id = 4\n",
      problems);
  std::vector<std::string> messages;
  for (const ConfigProblem& problem : problems) messages.push_back(problem.message);
  EXPECT_EQ(problems.size(), 3u);
  EXPECT_NE(std::find(messages.begin(), messages.end(),
                      "arm.elbow.id: the shoulder and elbow servos need different IDs"),
            messages.end());
  EXPECT_NE(std::find(messages.begin(), messages.end(),
                      "arm.poses.folded: the shoulder angle is outside the joint's limits"),
            messages.end());
  EXPECT_NE(std::find(messages.begin(), messages.end(),
                      "gripper.servo_id: the magnet servo's ID is already an arm joint's"),
            messages.end());
}

// The example hardware file in the documentation is a valid configuration.
TEST(DynamixelConfigTest, TheDocumentedExampleParsesWithoutProblems) {
  std::ifstream in(std::string(SORTIE_SOURCE_DIR) + "/docs/hardware_arm_camera.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::size_t begin = doc.find("```toml\n");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```", begin + 8);
  std::vector<ConfigProblem> problems;
  const ArmGripperConfig config =
      ParseArmGripperConfig(std::string_view(doc).substr(begin + 8, end - begin - 8), problems);
  for (const ConfigProblem& problem : problems)
    ADD_FAILURE() << problem.line << ": " << problem.message;
  EXPECT_EQ(config.arm.port, "/dev/ttyUSB0");
  EXPECT_EQ(config.gripper.released_angle_rad, 1.5708);
}

}  // namespace
}  // namespace sortie::hw::dynamixel
