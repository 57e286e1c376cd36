#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/cli/commands.h"

namespace sortie::app {
namespace {

struct CommandRun {
  int code;
  std::string out;
  std::string err;
};

CommandRun Graph(std::vector<std::string> args) {
  std::ostringstream out, err;
  const int code = GraphCommand({std::move(args), out, err});
  return {code, out.str(), err.str()};
}

std::string Mission(const std::string& name) {
  return std::string(SORTIE_SOURCE_DIR) + "/missions/" + name;
}

std::filesystem::path OutputDir() {
  const auto dir = std::filesystem::path(SORTIE_BINARY_DIR) / "graph_command_test";
  std::filesystem::create_directories(dir);
  return dir;
}

std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

TEST(GraphCommand, PickPlaceDotHasClustersRecoveryAndOperatorColours) {
  const CommandRun run = Graph({Mission("pick_place.mission")});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.out.find("digraph \"pick_place\""), std::string::npos);
  EXPECT_NE(run.out.find("subgraph \"cluster_airborne\""), std::string::npos);
  EXPECT_NE(run.out.find("subgraph \"cluster_working\""), std::string::npos);
  EXPECT_NE(run.out.find("\"Pick\" -> \"ResetVisualServoing\" [label=\"Reset"), std::string::npos);
  EXPECT_NE(run.out.find("retry 3\\l\", color=\"#d62728\""), std::string::npos);
  EXPECT_NE(run.out.find("\"Hovering\" -> \"WaitingForPackage\" [label=\"StartPicking"),
            std::string::npos);
  EXPECT_NE(run.out.find("color=\"#2ca02c\""), std::string::npos);
  EXPECT_NE(run.out.find("timeout 20 s => Reset"), std::string::npos);
}

TEST(GraphCommand, WritesDotFile) {
  const auto path = OutputDir() / "uav_basic.dot";
  std::filesystem::remove(path);
  const CommandRun run = Graph({Mission("uav_basic.mission"), "-o", path.string()});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  // The first line marks the file as sortie's (issue 17: only such files are overwritten).
  const std::string text = ReadAll(path);
  EXPECT_EQ(text.rfind("// Drawn by `sortie graph` from ", 0), 0u) << text.substr(0, 80);
  EXPECT_EQ(text.find("digraph \"uav_basic\" {"), text.find('\n') + 1);
}

TEST(GraphCommand, RendersSvgThroughGraphviz) {
  const auto path = OutputDir() / "pick_place.svg";
  std::filesystem::remove(path);
  const CommandRun run = Graph({Mission("pick_place.mission"), "-o", path.string()});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  const std::string svg = ReadAll(path);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("WaitingForPackage"), std::string::npos);
}

TEST(GraphCommand, BadUsageAndBadMissionsHaveTheirExitCodes) {
  EXPECT_EQ(Graph({}).code, kExitUsage);
  EXPECT_EQ(Graph({Mission("uav_basic.mission"), "-o", "x.png"}).code, kExitUsage);
  EXPECT_EQ(Graph({"/nonexistent.mission"}).code, kExitUsage);
  const auto bad = OutputDir() / "bad.mission";
  std::ofstream(bad) << "mission bad\n";
  const CommandRun run = Graph({bad.string()});
  EXPECT_EQ(run.code, kExitFailure);
  EXPECT_NE(run.err.find("error[E006]"), std::string::npos);
}

}  // namespace
}  // namespace sortie::app
