// `sortie replay`'s work (issue 21): one stored trial run again from nothing but what the trial
// database recorded of its campaign — the files by content, the engine, the tracker, the
// parameters and the seed — and compared with what was stored, bit for bit: the trace record by
// record and field by field, the samples value by value, then the trial's summary.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "app/trials/trial_database.h"
#include "app/trials/trial_watcher.h"
#include "dsl/mission_model.h"
#include "dsl/vocabulary.h"

namespace sortie::app {

struct ReplayReport {
  bool runnable = false;  // false: `problem` says why the trial could not be replayed at all
  std::string problem;
  // Differences between this build and the one that recorded the campaign, and recorded files
  // whose content no longer matches their recorded SHA-256: reported, never hidden.
  std::vector<std::string> mismatches;
  bool identical = false;  // trace, samples and summary equal bit for bit
  // The first divergence: where (time, which record or sample field) and both values.
  std::string divergence;
  std::int64_t trace_records = 0;
  std::int64_t samples = 0;
};

// How the replay is watched; neither changes what it computes (a person at the console may post
// operator events, which then show as a divergence).
struct ReplayOptions {
  double realtime_factor = 0.0;  // --realtime: pace against the wall clock (0: as fast as it goes)
  // --monitor: called with the loaded mission once; returns the watcher (e.g. the live console)
  // to attach, or null. The watcher lives until the replay returns.
  std::function<std::unique_ptr<TrialWatcher>(const dsl::MissionModel&, const dsl::Vocabulary&)>
      make_watcher;
  // Where a machine compiled on demand for an msm campaign reports its compile (or null).
  std::ostream* progress = nullptr;
};

ReplayReport ReplayStoredTrial(const TrialDatabase& database, std::int64_t campaign_id,
                               int trial_index, const ReplayOptions& options = {});

}  // namespace sortie::app
