// Campaign statistics: the thesis's Table 6.3 (pick success rate, overall success rate, pick-time
// range, mean absolute tracking errors), Table 6.4 (failure modes and counts) and the data of
// Figures 6.10 (per-axis MAE with bootstrap 95 % intervals) and 6.11 (pickup and total times), for
// one campaign or several side by side. `sortie stats` is a thin shell around this file.
//
// Definitions (docs/database.md repeats them for SQL users):
//  - pick success rate = packages held at some point (picks.pick_time not NULL) / packages the
//    trials were given (sum of trials.packages_total);  Table 6.3's 91/101
//  - overall success rate = trials with outcome 'success' / trials;  Table 6.3's 85/101
//  - pick times: picks.pick_time of the packages that were held; total times: picks.place_time
//  - packages placed in their slot: over the simulated trials only. Where a package came to rest
//    is observed from the simulated world; a trial flown on hardware (the hardware_trials table)
//    has no such ground truth and stores 0 placed, so it is left out of that ratio, and the
//    table says how many trials were (hardware_placed_unobserved).
//  - MAE per axis: the mean over trials of each trial's mean absolute error; its 95 % interval is
//    the percentile bootstrap over trials, with a fixed seed, so the same database always gives
//    the same interval.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "app/stats/confusion_matrix.h"
#include "app/trials/trial_database.h"

namespace sortie::app {

struct ConfidenceInterval {
  double low = 0.0;
  double high = 0.0;
  friend bool operator==(const ConfidenceInterval&, const ConfidenceInterval&) = default;
};

struct SummaryStatistics {
  int count = 0;
  double min = 0.0;
  double mean = 0.0;
  double max = 0.0;
};

// One bar of Figure 6.10.
struct AxisError {
  std::string axis;  // "x", "y", "z", "yaw", "vx", "vy", "vz"
  std::string unit;  // "m", "rad", "m/s"
  double mean = 0.0;
  ConfidenceInterval interval95;
};

struct CampaignStatistics {
  CampaignRecord campaign;
  CampaignCounts counts;
  std::optional<double> pick_success_rate;  // empty when no packages
  // Packages placed in their slot, over the trials whose packages the world observed (simulated
  // ones); hardware trials are counted in hardware_placed_unobserved instead.
  int placed_observed = 0;
  int placed_observed_total = 0;
  std::optional<double> placed_rate;            // empty when no observed packages
  int hardware_placed_unobserved = 0;           // hardware trials left out of the placed ratio
  std::optional<double> overall_success_rate;   // empty when no trials
  std::optional<SummaryStatistics> pick_time;   // s
  std::optional<SummaryStatistics> total_time;  // s
  std::vector<double> pick_times;               // s, in trial order (Figure 6.11)
  std::vector<double> total_times;              // s
  // Tracking errors over the whole flight (Figure 6.10's bars).
  int tracked_trials = 0;              // trials with tracking metrics
  std::vector<AxisError> errors;       // x, y, z, yaw, vx, vy, vz; empty if untracked
  std::optional<double> rms_position;  // m, mean over trials
  // The same while picking (Table 6.3's phase: app/trials/pick_observer.h PickingIntervals),
  // over the trials that picked; empty from a database made before picking_tracking.
  int picking_tracked_trials = 0;
  std::vector<AxisError> picking_errors;
  std::optional<double> picking_rms_position;  // m
  // Schema 3 (issue 16): how the trackers flew, summed over the trials that recorded it; 0 trials
  // from an older file.
  int tracker_usage_trials = 0;
  TrackerUsage tracker_usage;
  std::optional<double> mpc_converged_fraction;  // converged / solves; empty without solves
  std::vector<FailureModeCount> failure_modes;   // Table 6.4, most frequent first
  ConfusionMatrix injected_vs_diagnosed;         // issue 16 (confusion_matrix.h)
  // 95 % intervals of the two success rates (issue 17); empty with the rate.
  std::optional<ConfidenceInterval> pick_success_wilson, pick_success_clopper_pearson;
  std::optional<ConfidenceInterval> overall_success_wilson, overall_success_clopper_pearson;
};

// "MPC solves: N, converged within the tick: X (Y %), failed: Z" for a campaign whose trials
// solved the MPC (the rest of the solves spent their iteration budget); "" otherwise (issue 16).
std::string MpcSolvesLine(const CampaignStatistics& s);

// Fewer tracked trials than this make the bootstrap intervals of Figure 6.10 unreliable: `stats`
// warns.
inline constexpr int kFewTrialsForBootstrap = 10;

struct StatisticsOptions {
  int bootstrap_resamples = 2000;
  std::uint64_t bootstrap_seed = 20180601;
};

// Throws TrialDatabaseError (kNoSuchCampaign).
CampaignStatistics ComputeStatistics(const TrialDatabase& database, std::int64_t campaign_id,
                                     const StatisticsOptions& options = {});

std::optional<SummaryStatistics> Summarise(const std::vector<double>& values);

// Percentile-bootstrap interval of the mean of `samples` at `level` (0.95): `resamples` resamples
// drawn with std::mt19937_64(seed) (the same on every platform). Empty samples give {0, 0}.
ConfidenceInterval BootstrapMeanInterval(const std::vector<double>& samples, int resamples,
                                         std::uint64_t seed, double level = 0.95);

// Intervals of a binomial proportion `successes`/`trials` (0 <= successes <= trials, trials > 0)
// at `level`, computed with Boost.Math: Wilson's score interval (z the normal quantile), and the
// Clopper-Pearson "exact" interval from beta quantiles (0 and 1 at the ends k = 0 and k = n).
ConfidenceInterval WilsonInterval(int successes, int trials, double level = 0.95);
ConfidenceInterval ClopperPearsonInterval(int successes, int trials, double level = 0.95);

// Warnings about what the statistics cannot carry (issue 17): bootstrap intervals over fewer
// than kFewTrialsForBootstrap trials, and campaigns compared side by side that differ in their
// mission, world or fault scenario. One sentence each, without a prefix.
std::vector<std::string> StatisticsWarnings(const std::vector<CampaignStatistics>& campaigns);

// kCsv: one row per trial (campaign, trial, seed, outcome, failure mode, packages, times, the
// trial's tracking errors), read from `database`. kCsvMetrics: one row per metric, a column per
// campaign (the summary's numbers).
enum class StatisticsFormat { kTable, kJson, kCsv, kCsvMetrics };

// One row per trial of each campaign, in campaign then trial order; SI units.
void WriteTrialCsv(std::ostream& out, const TrialDatabase& database,
                   const std::vector<CampaignStatistics>& campaigns);

// Writes the statistics of one campaign, or of several side by side (a column each).
// Table: lengths in cm and times in s as in the thesis; JSON and CSV: SI units (m, s, rad).
// kCsv is written by WriteTrialCsv, which needs the database; here it is kCsvMetrics.
void WriteStatistics(std::ostream& out, const std::vector<CampaignStatistics>& campaigns,
                     StatisticsFormat format);

// Figure 6.11 (histograms of pickup and total times) and Figure 6.10 (MAE per axis with 95 %
// bootstrap intervals), one series per campaign, as standalone SVG documents.
std::string PickTimeHistogramSvg(const std::vector<CampaignStatistics>& campaigns);
std::string TrackingErrorSvg(const std::vector<CampaignStatistics>& campaigns);

}  // namespace sortie::app
