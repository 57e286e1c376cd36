// `sortie export`'s work (issue 21): a stored trial as an MCAP file (app/cli/mcap_writer.h) with
// the live console's channels and JSON Schemas (app/console/console_monitor.h, ConsoleChannels),
// built from the database alone, plus one channel per sample channel:
//   /sortie/mission      once, at t = 0 (the mission as the campaign recorded it)
//   /sortie/state, /sortie/transition, /sortie/rejection, /sortie/trace
//                        from the stored trace, as ConsoleMonitor::Record publishes them
//   /sortie/health, /sortie/pose, /sortie/scene
//                        from the samples, every feed period (0.05 s) as PublishFeed does
//   /sortie/samples/NAME every sample of channel NAME: {"time": t, FIELD: value, ...}
// Log times are mission time in ns.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "app/trials/trial_database.h"

namespace sortie::app {

struct TrialExport {
  std::string mcap;                                  // the file's bytes; "" on error
  std::string error;                                 // why not
  std::map<std::string, std::int64_t> topic_counts;  // messages per topic
};

TrialExport ExportTrialMcap(const TrialDatabase& database, std::int64_t campaign_id,
                            int trial_index);

}  // namespace sortie::app
