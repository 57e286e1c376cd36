#include <gtest/gtest.h>

#include <sstream>

#include "tests/layering/include_rules.h"

namespace sortie::layering {
namespace {

TEST(IncludeRules, SourceTreeKeepsTheDependencyArrowsOfTheDesign) {
  const auto violations = CheckTree(SORTIE_SOURCE_DIR);
  std::ostringstream report;
  for (const auto& v : violations) {
    report << v.file << ":" << v.line << ": includes \"" << v.include << "\" (" << v.rule << ")\n";
  }
  EXPECT_TRUE(violations.empty()) << report.str();
}

TEST(IncludeRules, ControllersIncludingHardwareWorldOrAppIsAViolation) {
  const auto violations = CheckSource("controllers/pid.cc",
                                      "#include \"controllers/pid.h\"\n"
                                      "#include <Eigen/Dense>\n"
                                      "#include \"hw/autopilot.h\"\n"
                                      "#include \"world/world.h\"\n"
                                      "  #  include \"app/cli/cli.h\"\n"
                                      "#include <btBulletDynamicsCommon.h>\n");
  ASSERT_EQ(violations.size(), 4u);
  EXPECT_EQ(violations[0].line, 3);
  EXPECT_EQ(violations[0].include, "hw/autopilot.h");
  EXPECT_EQ(violations[1].include, "world/world.h");
  EXPECT_EQ(violations[2].include, "app/cli/cli.h");
  EXPECT_EQ(violations[3].include, "btBulletDynamicsCommon.h");
}

TEST(IncludeRules, DslMayIncludeOnlyTheStandardLibraryAndItself) {
  const auto violations =
      CheckSource("dsl/parser.cc",
                  "#include <vector>\n#include \"dsl/ast.h\"\n"
                  "#include <Eigen/Core>\n#include <boost/msm/back/state_machine.hpp>\n"
                  "#include \"controllers/x.h\"\n#include <unistd.h>\n");
  ASSERT_EQ(violations.size(), 4u);
  EXPECT_EQ(violations[0].line, 3);
  EXPECT_EQ(violations[3].include, "unistd.h");
}

TEST(IncludeRules, HardwareInterfacesMayNotSeeTheWorldButSimulatedDriversMay) {
  EXPECT_EQ(CheckSource("hw/autopilot.h", "#include \"world/simulation.h\"\n").size(), 1u);
  EXPECT_TRUE(CheckSource("hw/sim/sim_autopilot.cc",
                          "#include \"world/simulation.h\"\n"
                          "#include \"controllers/types.h\"\n")
                  .empty());
}

TEST(IncludeRules, RealArmAndCameraDriversSeeTheirLibrariesButNeitherTheWorldNorTheSimulation) {
  EXPECT_TRUE(CheckSource("hw/dynamixel/servo_bus.cc",
                          "#include \"hw/arm.h\"\n"
                          "#include <boost/asio/serial_port.hpp>\n"
                          "#include <termios.h>\n")
                  .empty());
  EXPECT_TRUE(CheckSource("hw/camera/x.cc", "#include <opencv2/aruco.hpp>\n").empty());
  EXPECT_EQ(CheckSource("hw/dynamixel/x.cc", "#include \"hw/sim/sim_arm.h\"\n").size(), 1u);
  EXPECT_EQ(CheckSource("hw/camera/x.cc", "#include \"world/simulation.h\"\n").size(), 1u);
  EXPECT_EQ(CheckSource("hw/camera/x.cc", "#include <sqlite3.h>\n").size(), 1u);
}

TEST(IncludeRules, NothingOutsideAppIncludesApp) {
  EXPECT_EQ(CheckSource("world/x.cc", "#include \"app/behaviours/flight.h\"\n").size(), 1u);
  EXPECT_EQ(CheckSource("hw/sim/x.cc", "#include \"app/robot/robot_system.h\"\n").size(), 1u);
  EXPECT_EQ(CheckSource("dsl/x.cc", "#include \"app/trials/trial_runner.h\"\n").size(), 1u);
}

TEST(IncludeRules, EachRoomOfAppHasItsOwnComponent) {
  EXPECT_EQ(ComponentOf("app/cli/run_command.cc"), "app/cli");
  EXPECT_EQ(ComponentOf("app/behaviours/flight.cc"), "app/behaviours");
  EXPECT_EQ(ComponentOf("app/robot/robot_system.h"), "app/robot");
  EXPECT_EQ(ComponentOf("app/trials/trial_runner.cc"), "app/trials");
  EXPECT_EQ(ComponentOf("app/stats/statistics.cc"), "app/stats");
  EXPECT_EQ(ComponentOf("app/loose_file.cc"), "app");
  EXPECT_EQ(ComponentOf("hw/sim/sim_arm.cc"), "hw/sim");
  EXPECT_EQ(ComponentOf("base/check.h"), "base");
}

// The arrows inside app/ (DESIGN.md): cli -> all rooms; trials -> robot, behaviours;
// behaviours -> robot; robot -> nothing in app; stats -> the database's read side.
TEST(IncludeRules, CliMayIncludeEveryRoomButNoRoomIncludesCli) {
  EXPECT_TRUE(
      CheckSource("app/cli/run_command.cc",
                  "#include \"app/cli/commands.h\"\n#include \"app/trials/campaign.h\"\n"
                  "#include \"app/stats/statistics.h\"\n#include \"app/robot/robot_system.h\"\n"
                  "#include \"app/behaviours/behaviour_library.h\"\n"
                  "#include <boost/program_options.hpp>\n#include <unistd.h>\n")
          .empty());
  for (const char* room :
       {"app/trials/x.cc", "app/behaviours/x.cc", "app/robot/x.cc", "app/stats/x.cc"}) {
    const auto violations = CheckSource(room, "#include \"app/cli/commands.h\"\n");
    ASSERT_EQ(violations.size(), 1u) << room;
    EXPECT_EQ(violations[0].include, "app/cli/commands.h");
  }
}

TEST(IncludeRules, RobotSeesNothingInAppAndBehavioursSeeOnlyTheRobot) {
  const auto robot = CheckSource("app/robot/robot_system.h",
                                 "#include \"controllers/pid.h\"\n#include \"hw/arm.h\"\n"
                                 "#include \"app/trials/trial_result.h\"\n"
                                 "#include \"app/behaviours/behaviour_library.h\"\n"
                                 "#include \"dsl/trace.h\"\n");
  ASSERT_EQ(robot.size(), 3u);
  EXPECT_EQ(robot[0].line, 3);
  EXPECT_EQ(robot[0].include, "app/trials/trial_result.h");
  EXPECT_EQ(robot[2].include, "dsl/trace.h");
  const auto behaviours = CheckSource("app/behaviours/flight.cc",
                                      "#include \"app/robot/robot_system.h\"\n"
                                      "#include \"dsl/vocabulary.h\"\n"
                                      "#include \"app/trials/trial_result.h\"\n"
                                      "#include <sqlite3.h>\n");
  ASSERT_EQ(behaviours.size(), 2u);
  EXPECT_EQ(behaviours[0].include, "app/trials/trial_result.h");
  EXPECT_EQ(behaviours[1].include, "sqlite3.h");
}

TEST(IncludeRules, TrialsSeeBehavioursAndRobotButNotStatsOrProgramOptions) {
  const auto violations = CheckSource("app/trials/trial_runner.cc",
                                      "#include \"app/behaviours/behaviour_library.h\"\n"
                                      "#include \"app/robot/robot_system.h\"\n"
                                      "#include <sqlite3.h>\n"
                                      "#include \"app/stats/statistics.h\"\n"
                                      "#include <boost/program_options.hpp>\n");
  ASSERT_EQ(violations.size(), 2u);
  EXPECT_EQ(violations[0].include, "app/stats/statistics.h");
  EXPECT_EQ(violations[1].include, "boost/program_options.hpp");
}

TEST(IncludeRules, StatsSeeOnlyTheDatabasesReadSide) {
  const auto violations = CheckSource("app/stats/statistics.h",
                                      "#include \"app/trials/trial_database.h\"\n"
                                      "#include \"app/trials/trial_runner.h\"\n"
                                      "#include \"app/robot/robot_system.h\"\n");
  ASSERT_EQ(violations.size(), 2u);
  EXPECT_EQ(violations[0].include, "app/trials/trial_runner.h");
  EXPECT_EQ(violations[1].include, "app/robot/robot_system.h");
}

TEST(IncludeRules, AFileDirectlyInAppBelongsToNoRoomAndIsAViolation) {
  EXPECT_EQ(CheckSource("app/x.cc", "#include \"app/robot/robot_system.h\"\n").size(), 1u);
}

TEST(IncludeRules, EveryLayerMayIncludeTheCheckHeaderAndItIncludesOnlyStd) {
  for (const char* file : {"dsl/x.cc", "controllers/x.cc", "world/x.cc", "hw/x.cc", "hw/sim/x.cc",
                           "app/robot/x.cc", "app/stats/x.cc", "app/cli/x.cc"}) {
    EXPECT_TRUE(CheckSource(file, "#include \"base/check.h\"\n").empty()) << file;
  }
  EXPECT_EQ(CheckSource("base/check.h",
                        "#include <string>\n#include \"dsl/x.h\"\n#include <Eigen/Core>\n")
                .size(),
            2u);
}

TEST(IncludeRules, MavlinkDriverUsesAsioAndOpenSslButNeverTheSimulator) {
  EXPECT_TRUE(CheckSource("hw/mavlink/x.cc",
                          "#include <boost/asio/ip/udp.hpp>\n"
                          "#include <openssl/evp.h>\n"
                          "#include \"hw/autopilot.h\"\n")
                  .empty());
  EXPECT_EQ(CheckSource("hw/mavlink/x.cc", "#include \"hw/sim/sim_autopilot.h\"\n").size(), 1u);
  EXPECT_EQ(CheckSource("hw/mavlink/x.cc", "#include \"world/simulation.h\"\n").size(), 1u);
  EXPECT_EQ(CheckSource("hw/mavlink/x.cc", "#include <btBulletDynamicsCommon.h>\n").size(), 1u);
  EXPECT_EQ(CheckSource("hw/x.cc", "#include <boost/asio.hpp>\n").size(), 1u);
}

TEST(IncludeRules, FilesOutsideTheComponentFoldersAreNotChecked) {
  EXPECT_TRUE(CheckSource("tests/x.cc", "#include \"app/y.h\"\n").empty());
}

}  // namespace
}  // namespace sortie::layering
