#include "app/trials/campaign.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <ostream>
#include <thread>
#include <vector>

#include "base/check.h"

namespace sortie::app {

namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string FormatDuration(double seconds) {
  const long total = std::lround(std::max(0.0, seconds));
  char buffer[32];
  if (total >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60,
                  total % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld", total / 60, total % 60);
  }
  return buffer;
}

// Everything the workers share; guarded by `mutex` (the database too: one writer at a time).
struct CampaignRun {
  CampaignRun(TrialDatabase& database_in, const CampaignRecord& campaign_in,
              const TrialFunction& trial_in, const CampaignOptions& options_in,
              const std::function<double()>& clock_in, const std::vector<int>& pending_in)
      : database(database_in),
        campaign(campaign_in),
        trial(trial_in),
        options(options_in),
        clock(clock_in),
        pending(pending_in) {}

  TrialDatabase& database;
  const CampaignRecord& campaign;
  const TrialFunction& trial;
  const CampaignOptions& options;
  const std::function<double()>& clock;
  const std::vector<int>& pending;
  double start_time = 0.0;

  std::mutex mutex;
  std::size_t next = 0;  // into `pending`
  bool failed = false;
  CampaignReport report;
  std::size_t progress_width = 0;
  double last_plain_line = -1e300;  // wall time of the last plain (non-terminal) progress line

  bool StopRequested() const {
    return options.stop_requested != nullptr && options.stop_requested->load();
  }

  // Claims the next trial index; false when there is nothing more to start.
  bool Claim(int& index) {
    std::lock_guard lock(mutex);
    if (failed || next >= pending.size() || StopRequested()) return false;
    index = pending[next++];
    return true;
  }

  void Fail(CampaignReport::Status status, std::string message) {
    std::lock_guard lock(mutex);
    if (failed) return;
    failed = true;
    report.status = status;
    report.error = std::move(message);
  }

  // Writes a finished trial (under the lock) and updates the progress line.
  void Finish(int index, std::uint64_t seed, const TrialResult& result) {
    std::lock_guard lock(mutex);
    if (failed && report.status == CampaignReport::Status::kDatabaseError) return;
    try {
      database.WriteTrial(campaign.id, index, seed, result);
    } catch (const TrialDatabaseError& error) {
      if (!failed) {
        failed = true;
        report.status = CampaignReport::Status::kDatabaseError;
        report.error = error.what();
      }
      return;
    }
    ++report.trials_run;
    if (result.outcome == TrialOutcome::kSuccess) ++report.successes;
    if (result.outcome != TrialOutcome::kSuccess && options.progress != nullptr) {
      // A failure as it happens, on a line of its own (issue 17).
      if (options.progress_is_terminal && progress_width > 0) {
        *options.progress << '\r' << std::string(progress_width, ' ') << '\r';
      }
      *options.progress << "trial " << index << " (seed " << seed << "): " << result.failure_mode
                        << (result.failure_detail.empty() ? "" : ": " + result.failure_detail)
                        << "\n";
      progress_width = 0;
    }
    PrintProgressLocked();
  }

  void PrintProgressLocked() {
    if (options.progress == nullptr) return;
    const double now = clock();
    const double elapsed = now - start_time;
    const double rate = elapsed > 0.0 ? report.trials_run / elapsed : 0.0;
    const int done = report.trials_before + report.trials_run;
    const std::string line = FormatProgress(done, report.trials_total, report.successes, rate);
    if (!options.progress_is_terminal) {
      if (done < report.trials_total && now - last_plain_line < options.plain_progress_seconds) {
        return;
      }
      last_plain_line = now;
      *options.progress << line << "\n" << std::flush;
      return;
    }
    *options.progress << '\r' << line;
    if (line.size() < progress_width) {
      *options.progress << std::string(progress_width - line.size(), ' ');
    }
    progress_width = std::max(progress_width, line.size());
    options.progress->flush();
  }

  void Work() {
    int index = 0;
    while (Claim(index)) {
      const std::uint64_t seed = TrialSeed(campaign.seed_first, index);
      TrialResult result;
      const double trial_start = clock();
      try {
        result = trial(index, seed);
      } catch (const std::exception& error) {
        Fail(CampaignReport::Status::kTrialError, "trial " + std::to_string(index) + " (seed " +
                                                      std::to_string(seed) + "): " + error.what());
        return;
      } catch (...) {
        Fail(CampaignReport::Status::kTrialError, "trial " + std::to_string(index) + " (seed " +
                                                      std::to_string(seed) +
                                                      "): unknown exception");
        return;
      }
      result.wall_time = clock() - trial_start;
      Finish(index, seed, result);
    }
  }
};

}  // namespace

std::optional<CampaignShard> ParseCampaignShard(std::string_view text, std::string* error) {
  constexpr int kMaxShards = 100000;
  const auto fail = [&](const std::string& why) -> std::optional<CampaignShard> {
    if (error != nullptr) {
      *error = "--shard must be K/N with 1 <= K <= N <= " + std::to_string(kMaxShards) + ", got '" +
               std::string(text) + "'" + (why.empty() ? "" : ": " + why);
    }
    return std::nullopt;
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) return fail("no '/'");
  const auto number = [](std::string_view part, int* value) {
    const auto [end, status] = std::from_chars(part.data(), part.data() + part.size(), *value);
    return !part.empty() && status == std::errc() && end == part.data() + part.size();
  };
  CampaignShard shard;
  if (!number(text.substr(0, slash), &shard.index) || !number(text.substr(slash + 1), &shard.count))
    return fail("K and N are decimal integers");
  if (shard.count < 1 || shard.count > kMaxShards) return fail("N out of range");
  if (shard.index < 1 || shard.index > shard.count) return fail("K out of range (K counts from 1)");
  return shard;
}

TrialRange ShardTrials(int trial_count, const CampaignShard& shard) {
  SORTIE_CHECK(
      shard.count >= 1 && shard.index >= 1 && shard.index <= shard.count && trial_count >= 0,
      "ShardTrials: bad shard or trial count");
  const auto bound = [&](int k) {
    return static_cast<int>(static_cast<std::int64_t>(k) * trial_count / shard.count);
  };
  return {bound(shard.index - 1), bound(shard.index)};
}

std::string FormatProgress(int done, int total, int successes, double rate) {
  char buffer[160];
  const double percent = done > 0 ? 100.0 * successes / done : 0.0;
  int length = std::snprintf(buffer, sizeof buffer, "%d/%d trials  %d ok (%.1f%%)", done, total,
                             successes, percent);
  std::string line(buffer, static_cast<std::size_t>(std::max(0, length)));
  if (rate > 0.0) {
    length = std::snprintf(buffer, sizeof buffer, "  %.2f trials/s  %s left", rate,
                           FormatDuration((total - done) / rate).c_str());
    line.append(buffer, static_cast<std::size_t>(std::max(0, length)));
  }
  return line;
}

CampaignReport RunCampaign(TrialDatabase& database, std::int64_t campaign_id,
                           const TrialFunction& trial, const CampaignOptions& options) {
  const CampaignRecord campaign = database.ReadCampaign(campaign_id);
  const std::vector<int> finished = database.FinishedTrials(campaign_id);
  const CampaignCounts counts = database.Counts(campaign_id);

  const TrialRange range = options.shard ? ShardTrials(campaign.trial_count, *options.shard)
                                         : TrialRange{0, campaign.trial_count};
  std::vector<int> pending;
  int finished_in_range = 0;
  for (int index = range.first; index < range.end; ++index) {
    if (std::binary_search(finished.begin(), finished.end(), index)) {
      ++finished_in_range;
    } else {
      pending.push_back(index);
    }
  }
  if (options.max_trials >= 0 && pending.size() > static_cast<std::size_t>(options.max_trials)) {
    pending.resize(static_cast<std::size_t>(options.max_trials));
  }

  const std::function<double()> clock = options.wall_clock ? options.wall_clock : SteadySeconds;
  CampaignRun run(database, campaign, trial, options, clock, pending);
  run.start_time = clock();
  run.report.trials_total = range.end - range.first;
  run.report.trials_before = finished_in_range;
  run.report.successes = counts.successes;
  run.PrintProgressLocked();

  const int jobs = std::clamp(options.jobs, 1, std::max(1, static_cast<int>(pending.size())));
  if (jobs == 1) {
    run.Work();
  } else {
    std::vector<std::thread> workers;
    workers.reserve(static_cast<std::size_t>(jobs));
    for (int j = 0; j < jobs; ++j) workers.emplace_back([&run] { run.Work(); });
    for (std::thread& worker : workers) worker.join();
  }

  if (options.progress != nullptr && options.progress_is_terminal) {
    *options.progress << "\n" << std::flush;
  }
  CampaignReport report = std::move(run.report);
  report.wall_seconds = clock() - run.start_time;
  if (!run.failed) {
    report.status = report.trials_before + report.trials_run == report.trials_total
                        ? CampaignReport::Status::kComplete
                        : CampaignReport::Status::kStopped;
  }
  return report;
}

}  // namespace sortie::app
