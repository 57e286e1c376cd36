#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/behaviours/robot_vocabulary.h"
#include "app/cli/commands.h"

namespace sortie::app {
namespace {

struct CommandRun {
  int code;
  std::string out;
  std::string err;
};

CommandRun Check(std::vector<std::string> args) {
  std::ostringstream out, err;
  const int code = CheckCommand({std::move(args), out, err});
  return {code, out.str(), err.str()};
}

std::string Mission(const std::string& name) {
  return std::string(SORTIE_SOURCE_DIR) + "/missions/" + name;
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::path(SORTIE_BINARY_DIR) / "check_command_test" / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

TEST(CheckCommand, ShippedMissionsAreCleanOfErrors) {
  const CommandRun run = Check({Mission("uav_basic.mission"), Mission("pick_place.mission"),
                                Mission("visual_servo.mission")});
  EXPECT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.out.find("pick_place.mission: ok, 18 states"), std::string::npos) << run.out;
}

TEST(CheckCommand, PickPlaceAndVisualServoHaveNoWarningsAtAll) {
  const CommandRun run = Check({Mission("pick_place.mission"), Mission("visual_servo.mission")});
  EXPECT_EQ(run.code, kExitOk);
  EXPECT_EQ(run.err, "");
}

TEST(CheckCommand, UavBasicWarnsOnlyWhereTheThesisTablesStop) {
  const CommandRun run = Check({"--format", "json", Mission("uav_basic.mission")});
  EXPECT_EQ(run.code, kExitOk);
  // Landing is a dead end (W002); take-off, goal and landing have no timeout (W003).
  EXPECT_NE(run.out.find("\"errors\":0,\"warnings\":4"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\"code\":\"W002\""), std::string::npos);
}

TEST(CheckCommand, ErrorsExitOneWithCompilerStyleDiagnostics) {
  const std::string path = WriteTemp("bad.mission",
                                     "mission bad\nrobot uav\ninitial Landed\nstate Landed\n"
                                     "operator event Go\nLanded --Go--> Landed / tkeoff\n");
  const CommandRun run = Check({path});
  EXPECT_EQ(run.code, kExitFailure);
  EXPECT_NE(run.err.find(path + ":6:25: error[E012]: unknown action 'tkeoff'"), std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("hint: did you mean 'takeoff'?"), std::string::npos);
  EXPECT_NE(run.err.find("1 error, 0 warnings"), std::string::npos);
}

TEST(CheckCommand, JsonFormatGoesToStdout) {
  const std::string path = WriteTemp("bad_json.mission", "mission x\n");
  const CommandRun run = Check({"--format", "json", path});
  EXPECT_EQ(run.code, kExitFailure);
  EXPECT_EQ(run.err, "");
  EXPECT_EQ(run.out.rfind("{\"files\":[{\"file\":", 0), 0u) << run.out;
  EXPECT_NE(run.out.find("\"code\":\"E006\""), std::string::npos);
  EXPECT_NE(run.out.find("\"errors\":1,\"warnings\":0}\n"), std::string::npos);
}

TEST(CheckCommand, UnreadableInputAndUsageErrorsExitTwo) {
  EXPECT_EQ(Check({"/nonexistent/x.mission"}).code, kExitUsage);
  EXPECT_EQ(Check({}).code, kExitUsage);
  EXPECT_EQ(Check({"--format", "yaml", Mission("uav_basic.mission")}).code, kExitUsage);
  EXPECT_EQ(Check({"--bogus"}).code, kExitUsage);
}

TEST(CheckCommand, BinaryInputIsAMissionErrorNotACrash) {
  std::string junk;
  for (int i = 0; i < 5000; ++i) junk += static_cast<char>((i * 131) % 256);
  const CommandRun run = Check({WriteTemp("junk.mission", junk)});
  EXPECT_EQ(run.code, kExitFailure);
  EXPECT_NE(run.err.find("error[E001]"), std::string::npos);
}

TEST(CheckCommand, UnknownRobotIsAnError) {
  const CommandRun run = Check({WriteTemp("robot.mission", "mission r\nrobot submarine\n")});
  EXPECT_EQ(run.code, kExitFailure);
  EXPECT_NE(run.err.find("error[E036]: unknown robot 'submarine'"), std::string::npos);
}

TEST(CheckCommand, ListBehavioursShowsSignatures) {
  const CommandRun run = Check({"--list-behaviours"});
  EXPECT_EQ(run.code, kExitOk);
  EXPECT_NE(run.out.find("action\tpoke_grasp(amplitude = 0.05 m, period = 2 s)"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("internal\ttracking_lost(for = 0.5 s)"), std::string::npos);
  EXPECT_NE(run.out.find(
                "action\tuse_controller(name: \"acceleration\" | \"mpc\" | \"mpc_manipulator\")"),
            std::string::npos)
      << run.out;
}

TEST(CheckCommand, AControllerTheRobotDoesNotHaveIsAnErrorWithTheChoices) {
  const CommandRun run =
      Check({WriteTemp("pid.mission",
                       "mission p\nrobot uav_arm\ninitial A\noperator event Go\nstate A { entry "
                       "use_controller(\"pid\") }\nfinal state B\nA --Go--> B\n")});
  EXPECT_EQ(run.code, kExitFailure);
  EXPECT_NE(run.err.find("pid.mission:5:32: error[E031]: parameter 'name' of 'use_controller' "
                         "cannot be \"pid\""),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("hint: expected one of \"acceleration\", \"mpc\""), std::string::npos)
      << run.err;
}

TEST(RobotVocabulary, ArmRobotExtendsTheQuadrotor) {
  const auto uav = RobotVocabulary("uav");
  const auto arm = RobotVocabulary("uav_arm");
  ASSERT_TRUE(uav && arm);
  EXPECT_GT(arm->size(), uav->size());
  for (const auto& signature : uav->All()) EXPECT_GE(arm->Find(signature.name), 0);
  EXPECT_EQ(uav->Find("poke_grasp"), -1);
  EXPECT_FALSE(RobotVocabulary("boat"));
  EXPECT_TRUE(arm->Get(arm->Find("takeoff")).waits_for_outcome);
  EXPECT_EQ(arm->Get(arm->Find("battery_above")).kind, dsl::BehaviourKind::kGuard);
}

}  // namespace
}  // namespace sortie::app
