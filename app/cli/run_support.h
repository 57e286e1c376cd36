// Loading what `sortie run` flies — mission, world, OctoMap, fault scenario, operator script —
// with every input error reported (file, location, what was expected) before anything runs.
#pragma once

#include <signal.h>

#include <boost/program_options/variables_map.hpp>
#include <exception>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/behaviours/robot_vocabulary.h"
#include "app/cli/commands.h"
#include "app/trials/trial_database.h"
#include "app/trials/trial_runner.h"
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

// The whole text of the regular file `path`; nullopt when it is not one or cannot be opened.
std::optional<std::string> ReadWholeFile(const std::string& path);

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
// `check_options` carries the `--set` overrides of the mission's parameters.
bool LoadRun(const std::string& mission_path, const std::string& world_override,
             const std::string& faults_path, std::ostream& err, LoadedRun* loaded,
             const dsl::CheckOptions& check_options = {});

// A trial of the loaded mission in its world, with its OctoMap and fault scenario; the engine,
// the operator and the limits are the caller's (TrialSetup's defaults until set).
TrialSetup TrialSetupOf(const LoadedRun& loaded);

// `sortie run --hardware FILE` after the mission and world loaded: the pre-flight checks, then
// the trial on the wall clock, logged to --db as a hardware trial (app/cli/run_hardware.cc).
// `values` are the run command's options. Returns the exit code.
int RunOnHardware(const std::string& hardware_path, const std::string& mission_path,
                  const LoadedRun& loaded, const boost::program_options::variables_map& values,
                  const CommandContext& context);

// Reads an operator event script (dsl/event_script.h) and checks it against `model`
// (dsl::CheckEventScript). nullopt with "FILE:LINE: reason" for a script that does not parse, or
// one "FILE:LINE: CODE message (hint)" line per problem (E010 an unknown state, E011 an
// undeclared event, E043 arguments that do not match) for one the mission cannot play.
std::optional<dsl::EventScript> LoadEventScript(const dsl::MissionModel& model,
                                                const std::string& path, std::string* error);

// The operator of an unattended run, in this order: the `--events` script (`events_path` not
// empty; LoadEventScript), else the mission's `operator` section (MissionModel::operator_declared,
// checked by the checker), else none (an empty script: an unattended trial sends no operator
// event). nullopt with the reason for a script that does not parse or does not fit the mission.
std::optional<dsl::EventScript> UnattendedOperatorScript(const dsl::MissionModel& model,
                                                         const std::string& events_path,
                                                         std::string* error);

// The mission's `param` values as a campaign records them (effective value, overridden or not).
std::vector<CampaignParameter> CampaignParametersOf(const dsl::MissionModel& model);

// `sortie run --resume`: the campaign's recorded overrides become `options->overrides`. A `--set`
// given on the resuming command line must equal them; otherwise false, with the reason on `err`.
bool ResumedOverrides(const std::vector<CampaignParameter>& recorded, std::int64_t campaign_id,
                      std::ostream& err, dsl::CheckOptions* options);

// A trial database's error for a message "sortie run: TEXT": `error`'s text, which names the
// file already (TrialDatabaseError's messages start with its path); `db_path` is put in front
// only of a message that does not start with it. Issue 17: the database is named once.
std::string DatabaseErrorText(const std::string& db_path, const std::exception& error);

void PrintTrace(std::ostream& out, const std::vector<dsl::TraceRecord>& trace);

// Installs `handler` for SIGINT and SIGTERM while it lives; restores the previous handlers.
class ScopedStopSignals {
 public:
  explicit ScopedStopSignals(void (*handler)(int));
  ~ScopedStopSignals();
  ScopedStopSignals(const ScopedStopSignals&) = delete;
  ScopedStopSignals& operator=(const ScopedStopSignals&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

}  // namespace sortie::app
