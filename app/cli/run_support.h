// Loading what `sortie run` flies — mission, world, OctoMap, fault scenario, operator script —
// with every input error reported (file, location, what was expected) before anything runs.
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/behaviours/robot_vocabulary.h"
#include "app/cli/commands.h"
#include "dsl/event_script.h"
#include "dsl/mission_model.h"
#include "dsl/trace.h"
#include "hw/sim/fault_scenario.h"
#include "world/world_file.h"

namespace octomap {
class OcTree;
}

namespace sortie::app {

// A file shipped with sortie (e.g. "missions/pick_place.mission"): looked up in $SORTIE_HOME,
// beside the executable's parent folder (build/sortie -> ./missions), then the working folder.
// Returns the first that exists, else `relative` unchanged.
std::string ShippedPath(const std::string& relative);

struct LoadedRun {
  RobotMissionCheck check;
  std::string mission_text;
  std::string world_path;
  world::WorldDescription world;
  std::shared_ptr<const octomap::OcTree> octree;
  hw::sim::FaultScenario faults;
  std::string faults_text;
  int exit_code = 0;  // when LoadRun fails: kExitUsage (bad input, the mission's errors included)
};

// Checks the mission (diagnostics to `err`), loads the world (`world_override`, else the
// mission's `world`, relative to the mission file) and the fault scenario ("" for none), and
// checks that the world can produce every fault. False with loaded->exit_code set on error.
bool LoadRun(const std::string& mission_path, const std::string& world_override,
             const std::string& faults_path, std::ostream& err, LoadedRun* loaded);

// `sortie run --hardware FILE` after the mission and world loaded: the pre-flight checks
// (app/cli/run_hardware.cc). Returns the exit code; never arms.
int RunOnHardware(const std::string& hardware_path, const LoadedRun& loaded,
                  const CommandContext& context);

// Reads an operator event script (dsl/event_script.h); nullopt with "FILE:LINE: reason".
std::optional<dsl::EventScript> LoadEventScript(const std::string& path, std::string* error);

// The operator of an unattended run, in this order: the `--events` script (`events_path` not
// empty), else the mission's `operator` section (MissionModel::operator_declared), else the
// legacy default below. nullopt with "FILE:LINE: reason" for a script that does not parse.
std::optional<dsl::EventScript> UnattendedOperatorScript(const dsl::MissionModel& model,
                                                         const std::string& events_path,
                                                         std::string* error);

// LEGACY default operator, for a mission that declares no `operator` section and a run without
// `--events`: take off at 0.5 s if the mission has a Takeoff event, and, if it has StartPicking
// and a Hovering state, start picking the first time it hovers. This is the one place that
// guesses an operator from event and state names; the runner only plays the script it is given.
dsl::EventScript LegacyDefaultOperatorScript(const dsl::MissionModel& model);

void PrintTrace(std::ostream& out, const std::vector<dsl::TraceRecord>& trace);

}  // namespace sortie::app
