// The scenarios of missions/tests/history.mission (shallow history, issue 15) pass `sortie test` on
// both engines: the mission is compiled into sortie for this (app/CMakeLists.txt).
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "app/cli/commands.h"

namespace sortie::app {
namespace {

TEST(HistoryScenarios, PassOnTheInterpreterAndTheGeneratedMachine) {
  const std::string scenario = std::string(SORTIE_SOURCE_DIR) + "/missions/tests/history.scenario";
  const std::vector<const char*> argv = {"sortie", "test", scenario.c_str()};
  std::ostringstream out, err;
  const int code = Main(static_cast<int>(argv.size()), argv.data(), out, err);
  EXPECT_EQ(code, kExitOk) << out.str() << err.str();
  EXPECT_NE(out.str().find("8 scenarios"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("scenario 'a pause in the close view resumes the close view' [msm]"),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("PASS [msm]"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("PASS [interp]"), std::string::npos) << out.str();
  EXPECT_EQ(out.str().find("FAIL"), std::string::npos) << out.str();
  EXPECT_EQ(out.str().find("msm skipped"), std::string::npos) << out.str();
}

}  // namespace
}  // namespace sortie::app
