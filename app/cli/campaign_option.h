// `--campaign ID` of the commands that read one campaign's trials back (`sortie export`, `plot`,
// `replay`).
#pragma once

#include <boost/program_options/variables_map.hpp>
#include <cstdint>
#include <optional>
#include <ostream>

#include "app/trials/trial_database.h"

namespace sortie::app {

// The campaign `--campaign ID` names, else the latest in `database`. nullopt, with "sortie
// COMMAND: DB: no campaign" on `err`, when the database has none or ID is 0: the command exits 2.
inline std::optional<std::int64_t> CampaignToRead(
    const TrialDatabase& database, const boost::program_options::variables_map& values,
    const char* command, std::ostream& err) {
  const std::int64_t campaign_id = values.count("campaign") ? values["campaign"].as<std::int64_t>()
                                                            : database.LatestCampaign().value_or(0);
  if (campaign_id == 0) {
    err << "sortie " << command << ": " << database.path().string() << ": no campaign\n";
    return std::nullopt;
  }
  return campaign_id;
}

}  // namespace sortie::app
