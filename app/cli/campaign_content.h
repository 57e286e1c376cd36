// A campaign's inputs by content (issues 17 and 21): what `sortie run` records in the trial
// database (CampaignSpec::files and the run parameters), and how `sortie replay` gets them back
// as files to load exactly as `run` loaded them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/run_support.h"
#include "app/trials/trial_database.h"
#include "app/trials/trial_runner.h"

namespace sortie::app {

// `--samples RATE|off`: a rate in Hz in (0, 1000], or 0 for "off"; nullopt for anything else.
std::optional<double> ParseSampleRate(const std::string& text);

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
