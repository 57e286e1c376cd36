// The mission vocabulary of sortie's robots: the signatures (name, kind, typed parameters with
// units, summary) of the behaviours a robot has, derived from the behaviour registry
// (app/behaviours/behaviour_registry.h), where each behaviour is defined once with its code.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dsl/checker.h"
#include "dsl/vocabulary.h"

namespace sortie::app {

// Robots with a vocabulary: "uav" (quadrotor only) and "uav_arm" (quadrotor with the 2-DOF arm,
// magnetic gripper and camera of the thesis's chapter 6). nullopt for any other name.
std::optional<dsl::Vocabulary> RobotVocabulary(const std::string& robot);

// The robot names RobotVocabulary knows, for messages.
std::vector<std::string> KnownRobots();

// The robot used when a mission file declares none.
inline constexpr const char* kDefaultRobot = "uav_arm";

// A mission file checked against its robot's vocabulary: `robot_override` if not empty, else the
// file's `robot` declaration, else kDefaultRobot. An unknown robot is an E036 error; an
// unreadable file an E000 (result.input_unreadable).
struct RobotMissionCheck {
  dsl::CheckResult result;
  std::optional<dsl::Vocabulary> vocabulary;  // the one used (absent for an unknown robot)
};
// `options` carries per-run `param` overrides (`--set`, dsl::CheckOptions).
RobotMissionCheck CheckMissionForRobot(const std::string& path, const std::string& robot_override,
                                       const dsl::CheckOptions& options = {});

}  // namespace sortie::app
