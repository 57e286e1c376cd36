// Campaigns: N seeded trials of one mission on J worker threads, each finished trial written to
// the trial database in its own transaction (DESIGN.md, "Trial database"; issue 9).
//
// The trial itself is a TrialFunction, so that the simulator (or a unit-test stand-in) plugs in
// without this file knowing it. A trial's result must depend only on its seed: the campaign gives
// trial i the seed TrialSeed(campaign seed, i) whatever J is, and the rows are keyed by
// (campaign id, trial index), so the database holds the same rows for --jobs 1 and --jobs 2
// (wall times aside). Resuming runs exactly the trial indices the database does not hold yet.
//
// Typical use by `sortie run`:
//   TrialDatabase db(db_path);
//   const std::int64_t id = resume ? *resume_id : db.CreateCampaign(spec);
//   CampaignOptions options;
//   options.jobs = jobs;
//   if (isatty(STDOUT_FILENO)) options.progress = &std::cout;
//   const CampaignReport report = RunCampaign(db, id, trial_function, options);
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

#include "app/trials/trial_database.h"
#include "app/trials/trial_result.h"

namespace sortie::app {

// Flies one trial. Called concurrently from `jobs` threads, so it must share no mutable state
// between calls (build the simulator, world and engine inside). It may throw: the campaign then
// stops and reports the message (the trial is not written; --resume retries it).
using TrialFunction = std::function<TrialResult(int trial_index, std::uint64_t seed)>;

// Issue 22: `--shard K/N`, the K-th (1-based) of N disjoint, contiguous slices of a campaign's
// trial indices. Slice K holds indices [floor((K-1) T / N), floor(K T / N)) of T trials, so the N
// slices cover 0..T-1 exactly once and differ in size by at most one. A shard's database holds the
// whole campaign's record (the same seed range and trial count as a single-machine run) and only
// its slice's trials; `sortie merge` (app/trials/campaign_merge.h) joins the N databases.
struct CampaignShard {
  int index = 1;  // K, 1..count
  int count = 1;  // N, >= 1
  friend bool operator==(const CampaignShard&, const CampaignShard&) = default;
};
// Parses "K/N" (decimal, 1 <= K <= N <= 100000); on failure returns nothing and says why.
std::optional<CampaignShard> ParseCampaignShard(std::string_view text, std::string* error);
// The shard's trial indices [first, end) of a campaign of `trial_count` trials (may be empty when
// N > T).
struct TrialRange {
  int first = 0;
  int end = 0;
};
TrialRange ShardTrials(int trial_count, const CampaignShard& shard);

struct CampaignOptions {
  int jobs = 1;  // worker threads, >= 1 (capped at the number of trials left)
  // Where the progress line goes ("\r"-rewritten, a final "\n"), or nullptr for none. The caller
  // decides whether its stdout is a terminal.
  std::ostream* progress = nullptr;
  // Whether `progress` is a terminal. If not (a pipe, a log file), a plain line is written at most
  // every `plain_progress_seconds` of wall time, and at the end, instead of a rewritten one.
  bool progress_is_terminal = true;
  double plain_progress_seconds = 5.0;
  // Failed trials are reported on `progress` as they happen: "trial 12 (seed 13): MODE: detail".
  // Monotonic wall clock in seconds, for trial wall times, the rate and the time left; must be
  // callable from any thread. Empty: std::chrono::steady_clock.
  std::function<double()> wall_clock;
  // Checked before each trial starts: when it becomes true (e.g. on SIGINT) no new trial starts,
  // the ones in flight finish and are written, and the report says kStopped.
  const std::atomic<bool>* stop_requested = nullptr;
  // Start at most this many trials in this call (< 0: all that are left); the rest stay for a
  // later resume. For tests and for `--limit`-style partial runs.
  int max_trials = -1;
  // Run only this slice of the campaign's trials (issue 22); the report's totals are then the
  // slice's. Empty: every trial.
  std::optional<CampaignShard> shard;
};

struct CampaignReport {
  enum class Status {
    kComplete,       // every trial of the campaign is in the database
    kStopped,        // stop_requested or max_trials left trials to resume
    kDatabaseError,  // writing failed (busy, read-only, disk full): `error` says why
    kTrialError,     // the TrialFunction threw: `error` holds its message
  };
  Status status = Status::kComplete;
  std::string error;
  int trials_total = 0;       // the campaign's planned trial count (the shard's, with a shard)
  int trials_before = 0;      // already in the database when this call started
  int trials_run = 0;         // run and written by this call
  int successes = 0;          // successes among all written trials of the campaign
  double wall_seconds = 0.0;  // duration of this call
};

// Runs the campaign's missing trials (all of them for a new campaign). Throws TrialDatabaseError
// only before any trial starts (e.g. kNoSuchCampaign); later problems are in the report.
CampaignReport RunCampaign(TrialDatabase& database, std::int64_t campaign_id,
                           const TrialFunction& trial, const CampaignOptions& options = {});

// The progress line without the leading "\r": "37/101 trials  31 ok (83.8%)  2.10 trials/s
// 0:30 left". `rate` in trials per second (<= 0: unknown, and no time left is shown).
std::string FormatProgress(int done, int total, int successes, double rate);

}  // namespace sortie::app
