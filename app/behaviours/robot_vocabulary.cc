#include "app/behaviours/robot_vocabulary.h"

#include "app/behaviours/behaviour_registry.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace sortie::app {

std::optional<dsl::Vocabulary> RobotVocabulary(const std::string& robot) {
  if (robot != "uav" && robot != "uav_arm") return std::nullopt;
  const bool arm = robot == "uav_arm";
  dsl::Vocabulary vocabulary;
  for (const BehaviourDefinition& definition : RobotBehaviours().All()) {
    if (definition.needs == Capability::kArm && !arm) continue;
    vocabulary.Add(definition.Signature());
  }
  return vocabulary;
}

std::vector<std::string> KnownRobots() { return {"uav", "uav_arm"}; }

RobotMissionCheck CheckMissionForRobot(const std::string& path, const std::string& robot_override,
                                       const dsl::CheckOptions& options) {
  RobotMissionCheck check;
  std::error_code error;
  std::ifstream stream;
  if (std::filesystem::is_regular_file(path, error)) stream.open(path, std::ios::binary);
  if (!stream.is_open() || !stream) {
    check.vocabulary = RobotVocabulary(kDefaultRobot);
    check.result = dsl::CheckMissionFile(path, *check.vocabulary, options);
    return check;
  }
  std::ostringstream buffer;
  buffer << stream.rdbuf();
  const std::string text = std::move(buffer).str();
  std::string robot = robot_override;
  if (robot.empty()) robot = dsl::DeclaredRobot(text).value_or(kDefaultRobot);
  check.vocabulary = RobotVocabulary(robot);
  if (!check.vocabulary) {
    dsl::Diagnostic diagnostic;
    diagnostic.code = "E036";
    diagnostic.location = {path, 0, 0};
    diagnostic.message = "unknown robot '" + robot + "'";
    std::string known;
    for (const std::string& name : KnownRobots()) known += (known.empty() ? "" : ", ") + name;
    diagnostic.hint = "known robots: " + known;
    check.result.diagnostics.push_back(std::move(diagnostic));
    return check;
  }
  check.result = dsl::CheckMissionText(text, path, *check.vocabulary,
                                       dsl::FileSystemImportResolver(), options);
  return check;
}

}  // namespace sortie::app
