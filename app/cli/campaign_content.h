// A campaign's inputs by content (issues 17 and 21): what `sortie run` records in the trial
// database (CampaignSpec::files and the run parameters), and how `sortie replay` gets them back
// as files to load exactly as `run` loaded them.
#pragma once

#include <boost/program_options/variables_map.hpp>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/run_support.h"
#include "app/trials/campaign.h"
#include "app/trials/trial_database.h"
#include "app/trials/trial_runner.h"

namespace sortie::app {

// `--samples RATE|off`: a rate in Hz in (0, 1000], or 0 for "off"; nullopt for anything else.
std::optional<double> ParseSampleRate(const std::string& text);

// `path` absolute and canonical, as campaigns record their files' paths (a path that does not
// resolve: absolute and lexically normal).
std::string Canonical(const std::string& path);

// Everything `run` read to fly the campaign: the mission and every import (from the checked
// model's source files), the world and its OctoMap file, the fault scenario and the --events
// script ("" paths: none). Paths are absolute and canonical. False with `error` set when a file
// cannot be read again (removed meanwhile).
bool CollectCampaignFiles(const LoadedRun& loaded, const std::string& mission_path,
                          const std::string& faults_path, const std::string& events_path,
                          std::vector<CampaignFile>* files, std::string* error);

// The run parameters besides the files, as the JSON object stored in campaigns.parameters:
// {"max_time":900.0,"safe_wait_limit":20.0,"control_rate_hz":100.0,"sample_rate":50.0,
//  "monitor":false}. `monitored`: the operator was a person at the console (--monitor), whose
// events a replay cannot repeat.
std::string RunParametersJson(const TrialSetup& setup, bool monitored);

// The trackers' configuration as campaigns.controller_config records it: every tuning value of
// `config` that decides a trial (the tracker chosen, the connector's rate, the acceleration
// controller (6.1)-(6.6), the MPC of §6.3.2 and its model (4.1), the status monitor, the
// estimators (6.8)-(6.9), the reference polynomials, the integral action and the servoing and
// timeout constants), as one JSON object in a fixed order, so that two builds compare by text.
std::string ControllerConfigJson(const RobotSystemConfig& config);

// `sortie run --resume`, before anything loads: each recorded file read again from its recorded
// path. One line per file whose content is not the recorded one, e.g. "the world /w/a.toml
// changed since the campaign was created (SHA-256 0123456789ab... then, 456789abcdef... now)",
// or "... cannot be read now". Empty: every file is as recorded.
std::vector<std::string> ChangedCampaignFiles(const std::vector<CampaignFile>& recorded);

// `sortie run --resume`, after the inputs loaded: the files read now (CollectCampaignFiles)
// against the recorded ones, by role, path and content, one line per difference ("now also
// reads the import /m/b.mission", "no longer reads ..."). Empty: the same files.
std::vector<std::string> CampaignFileListDifferences(const std::vector<CampaignFile>& recorded,
                                                     const std::vector<CampaignFile>& now);

// The first 12 hex digits of a SHA-256, as the messages above show it.
std::string ShortHash(const std::string& sha256);

// A campaign to finish with `sortie run --resume` (issue 17): its record, files, `--set`
// overrides and shard, and the paths it read its inputs from (the recorded canonical paths).
struct ResumedCampaign {
  CampaignRecord record;
  std::vector<CampaignFile> files;
  std::vector<CampaignParameter> parameters;
  std::optional<CampaignShard> shard;
  std::string mission_path;
  std::string world_path;
  std::string faults_path;  // "" = none
  std::string events_path;  // "" = the mission's operator section, or none
};

// Reads campaign `asked` (0: the latest) of the database at `db_path`, read-only. A campaign
// that did not record its inputs by content (one of a version-1 database: sortie 0.1, or a
// campaign made without its files) is refused: nothing shows that a resume would run the same
// campaign. nullopt, with the reason on `err`, when it cannot be resumed.
std::optional<ResumedCampaign> ReadResumedCampaign(const std::string& db_path, std::int64_t asked,
                                                   std::ostream& err);

// The options of the resuming command line (`sortie run`'s `values`) that were given against
// the record: mission, --world, --faults / --no-faults, --events, --engine, --controller,
// --max-time, --samples, --seed, --trials and --shard must equal it (paths compared canonical).
// False, with each difference on `err`, otherwise.
bool ResumeOptionsAgree(const ResumedCampaign& campaign,
                        const boost::program_options::variables_map& values, std::ostream& err);

// The resumed trial setup against the record: the run parameters (campaigns.parameters), the
// trackers' configuration (ControllerConfigJson), the sortie version and the source hash this
// sortie was built from. False, with each difference on `err`, otherwise.
bool ResumedSettingsAgree(const ResumedCampaign& campaign, const TrialSetup& setup,
                          std::ostream& err);

// Prints why campaign `campaign` is not resumed: "sortie run: campaign N: REASON" per reason,
// then that nothing was run.
void RefuseResume(const ResumedCampaign& campaign, const std::vector<std::string>& reasons,
                  std::ostream& err);

// The recorded files written out under a fresh temporary folder, each at ROOT + its recorded
// absolute path, so that relative references between them resolve as they did. Removed with
// the object.
class MaterializedCampaign {
 public:
  // Throws std::runtime_error when the folder or a file cannot be written.
  explicit MaterializedCampaign(const std::vector<CampaignFile>& files);
  ~MaterializedCampaign();
  MaterializedCampaign(const MaterializedCampaign&) = delete;
  MaterializedCampaign& operator=(const MaterializedCampaign&) = delete;

  // Where the first file of `role` was written; "" when the campaign has none.
  std::string PathOf(const std::string& role) const;
  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
  std::vector<std::pair<std::string, std::filesystem::path>> written_;  // role, path
};

}  // namespace sortie::app
