#include "app/trials/campaign.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "tests/app/database_test_support.h"

namespace sortie::app {
namespace {

using testing_support::DumpDatabase;
using testing_support::FakeTrialForTests;
using testing_support::Sql;
using testing_support::TempDirectory;
using testing_support::TestCampaignSpec;

// A fresh database holding one campaign; returns its id.
std::int64_t NewCampaign(const std::filesystem::path& path, int trials, std::uint64_t seed) {
  TrialDatabase database(path);
  return database.CreateCampaign(TestCampaignSpec(trials, seed));
}

// Records every (index, seed) the campaign asked for; thread-safe.
class RecordingTrial {
 public:
  explicit RecordingTrial(FakeTrialForTests fake = {}) : fake_(fake) {}
  TrialFunction Function() {
    return [this](int index, std::uint64_t seed) {
      {
        std::lock_guard lock(mutex_);
        calls_.emplace_back(index, seed);
      }
      return fake_(index, seed);
    };
  }
  std::multiset<int> Indices() const {
    std::lock_guard lock(mutex_);
    std::multiset<int> indices;
    for (const auto& [index, seed] : calls_) indices.insert(index);
    return indices;
  }
  std::vector<std::pair<int, std::uint64_t>> Calls() const {
    std::lock_guard lock(mutex_);
    return calls_;
  }

 private:
  FakeTrialForTests fake_;
  mutable std::mutex mutex_;
  std::vector<std::pair<int, std::uint64_t>> calls_;
};

std::multiset<int> Range(int first, int last) {
  std::multiset<int> indices;
  for (int i = first; i < last; ++i) indices.insert(i);
  return indices;
}

TEST(Campaign, RunsEveryTrialWithSeedCampaignSeedPlusIndex) {
  TempDirectory dir("seeds");
  const auto path = dir / "sortie.db";
  const std::int64_t id = NewCampaign(path, 6, 500);
  TrialDatabase database(path);
  RecordingTrial trial;
  const CampaignReport report = RunCampaign(database, id, trial.Function());
  EXPECT_EQ(report.status, CampaignReport::Status::kComplete);
  EXPECT_EQ(report.trials_total, 6);
  EXPECT_EQ(report.trials_before, 0);
  EXPECT_EQ(report.trials_run, 6);
  auto calls = trial.Calls();
  std::sort(calls.begin(), calls.end());
  ASSERT_EQ(calls.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(calls[i], std::make_pair(i, std::uint64_t{500} + i));
  }
  EXPECT_EQ(Sql(path, "SELECT group_concat(seed) FROM trials"), "500,501,502,503,504,505\n");
  EXPECT_EQ(report.successes, database.Counts(id).successes);
}

TEST(Campaign, OneAndTwoJobsGiveIdenticalDatabases) {
  TempDirectory dir("jobs");
  const auto one = dir / "one.db";
  const auto two = dir / "two.db";
  for (const auto& [path, jobs] : {std::pair{one, 1}, std::pair{two, 2}}) {
    const std::int64_t id = NewCampaign(path, 24, 77);
    TrialDatabase database(path);
    CampaignOptions options;
    options.jobs = jobs;
    EXPECT_EQ(RunCampaign(database, id, FakeTrialForTests{}, options).status,
              CampaignReport::Status::kComplete);
  }
  const std::string dump = DumpDatabase(one);
  EXPECT_EQ(dump, DumpDatabase(two));
  EXPECT_EQ(Sql(one, "SELECT count(*) FROM trials"), "24\n");
  EXPECT_EQ(Sql(one, "SELECT count(*) FROM transitions"), std::to_string(24 * 40) + "\n");
}

TEST(Campaign, ResumeRunsOnlyTheMissingTrialsAndMatchesAnUninterruptedRun) {
  TempDirectory dir("resume");
  const auto interrupted = dir / "interrupted.db";
  const auto uninterrupted = dir / "uninterrupted.db";
  const std::int64_t id = NewCampaign(interrupted, 20, 9);
  {
    TrialDatabase database(interrupted);
    RecordingTrial trial;
    CampaignOptions options;
    options.jobs = 2;
    options.max_trials = 7;
    const CampaignReport report = RunCampaign(database, id, trial.Function(), options);
    EXPECT_EQ(report.status, CampaignReport::Status::kStopped);
    EXPECT_EQ(report.trials_run, 7);
    EXPECT_EQ(trial.Indices(), Range(0, 7));
  }
  {
    TrialDatabase database(interrupted);
    RecordingTrial trial;
    CampaignOptions options;
    options.jobs = 2;
    const CampaignReport report = RunCampaign(database, id, trial.Function(), options);
    EXPECT_EQ(report.status, CampaignReport::Status::kComplete);
    EXPECT_EQ(report.trials_before, 7);
    EXPECT_EQ(report.trials_run, 13);
    EXPECT_EQ(trial.Indices(), Range(7, 20));  // each missing trial once, no finished one again
    EXPECT_EQ(report.successes, database.Counts(id).successes);
  }
  {
    const std::int64_t same_id = NewCampaign(uninterrupted, 20, 9);
    TrialDatabase database(uninterrupted);
    RunCampaign(database, same_id, FakeTrialForTests{});
  }
  EXPECT_EQ(DumpDatabase(interrupted), DumpDatabase(uninterrupted));
  // The dump includes each trial's tracker usage (schema 3, issue 16): all 20 are stored.
  EXPECT_EQ(Sql(interrupted, "SELECT count(*) FROM tracker_usage"), "20\n");
}

TEST(Campaign, ResumingACompleteCampaignRunsNothing) {
  TempDirectory dir("complete");
  const auto path = dir / "sortie.db";
  const std::int64_t id = NewCampaign(path, 3, 0);
  TrialDatabase database(path);
  RunCampaign(database, id, FakeTrialForTests{});
  RecordingTrial trial;
  const CampaignReport report = RunCampaign(database, id, trial.Function());
  EXPECT_EQ(report.status, CampaignReport::Status::kComplete);
  EXPECT_EQ(report.trials_run, 0);
  EXPECT_TRUE(trial.Indices().empty());
}

TEST(Campaign, UnknownCampaignThrowsBeforeAnyTrial) {
  TempDirectory dir("unknown");
  TrialDatabase database(dir / "sortie.db");
  RecordingTrial trial;
  try {
    RunCampaign(database, 4, trial.Function());
    FAIL() << "expected TrialDatabaseError";
  } catch (const TrialDatabaseError& error) {
    EXPECT_EQ(error.kind(), TrialDatabaseError::Kind::kNoSuchCampaign);
  }
  EXPECT_TRUE(trial.Indices().empty());
}

TEST(Campaign, StopRequestFinishesTheTrialInFlightAndStartsNoOther) {
  TempDirectory dir("stop");
  const auto path = dir / "sortie.db";
  const std::int64_t id = NewCampaign(path, 10, 0);
  TrialDatabase database(path);
  std::atomic<bool> stop{false};
  CampaignOptions options;
  options.stop_requested = &stop;
  const CampaignReport report = RunCampaign(
      database, id,
      [&](int index, std::uint64_t seed) {
        if (index == 3) stop = true;  // as a SIGINT handler would
        return FakeTrialForTests{}(index, seed);
      },
      options);
  EXPECT_EQ(report.status, CampaignReport::Status::kStopped);
  EXPECT_EQ(database.FinishedTrials(id), (std::vector<int>{0, 1, 2, 3}));
}

TEST(Campaign, ThrowingTrialStopsTheCampaignWithItsMessageAndKeepsFinishedTrials) {
  TempDirectory dir("throw");
  const auto path = dir / "sortie.db";
  const std::int64_t id = NewCampaign(path, 10, 100);
  TrialDatabase database(path);
  const CampaignReport report = RunCampaign(database, id, [](int index, std::uint64_t seed) {
    if (index == 2) throw std::runtime_error("world file has no shelf");
    return FakeTrialForTests{}(index, seed);
  });
  EXPECT_EQ(report.status, CampaignReport::Status::kTrialError);
  EXPECT_EQ(report.error, "trial 2 (seed 102): world file has no shelf");
  EXPECT_EQ(database.FinishedTrials(id), (std::vector<int>{0, 1}));
}

TEST(Campaign, DatabaseErrorStopsTheCampaignAndKeepsFinishedTrials) {
  TempDirectory dir("dberror");
  const auto path = dir / "sortie.db";
  const std::int64_t id = NewCampaign(path, 10, 0);
  TrialDatabase database(path);
  const CampaignReport report = RunCampaign(database, id, [](int index, std::uint64_t seed) {
    TrialResult result = FakeTrialForTests{}(index, seed);
    if (index == 4) result.packages_placed = 5;  // more than packages_total: CHECK fails
    return result;
  });
  EXPECT_EQ(report.status, CampaignReport::Status::kDatabaseError);
  EXPECT_NE(report.error.find("CHECK constraint failed"), std::string::npos) << report.error;
  EXPECT_EQ(database.FinishedTrials(id), (std::vector<int>{0, 1, 2, 3}));
}

TEST(Campaign, ReaderQueriesTheDatabaseWhileTheCampaignWrites) {
  TempDirectory dir("reader");
  const auto path = dir / "sortie.db";
  const std::int64_t id = NewCampaign(path, 8, 0);
  TrialDatabase database(path);
  std::vector<int> seen;
  RunCampaign(database, id, [&](int index, std::uint64_t seed) {
    // Another process's view (e.g. `sortie stats` run during a campaign), between two writes.
    TrialDatabase reader(path, {.mode = TrialDatabase::Mode::kReadOnly, .busy_timeout_ms = 0});
    seen.push_back(reader.Counts(id).trials);
    return FakeTrialForTests{}(index, seed);
  });
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
}

TEST(Campaign, ProgressLineShowsDoneSuccessesRateAndTimeLeft) {
  EXPECT_EQ(FormatProgress(37, 101, 31, 2.1),
            "37/101 trials  31 ok (83.8%)  2.10 trials/s  0:30 left");
  EXPECT_EQ(FormatProgress(0, 101, 0, 0.0), "0/101 trials  0 ok (0.0%)");
  EXPECT_EQ(FormatProgress(1, 5000, 1, 1.0),
            "1/5000 trials  1 ok (100.0%)  1.00 trials/s  1:23:19 left");
}

TEST(Campaign, WritesTheProgressLineToTheGivenStreamWithAWallClock) {
  TempDirectory dir("progress");
  const auto path = dir / "sortie.db";
  const std::int64_t id = NewCampaign(path, 4, 0);
  TrialDatabase database(path);
  std::ostringstream progress;
  double now = 0.0;  // one second per clock reading: the start, then two per trial
  CampaignOptions options;
  options.progress = &progress;
  options.wall_clock = [&now] { return now += 1.0; };
  const CampaignReport report = RunCampaign(database, id, FakeTrialForTests{}, options);
  const std::string text = progress.str();
  EXPECT_EQ(text.front(), '\r');
  EXPECT_EQ(text.back(), '\n');
  const std::string last = text.substr(text.rfind('\r') + 1);
  EXPECT_EQ(last.rfind("4/4 trials  " + std::to_string(report.successes) + " ok", 0), 0u) << last;
  // The start and after each trial, plus a clearing "\r...\r" before each failure's own line.
  const int failures = 4 - report.successes;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 5 + 2 * failures);
  int failure_lines = 0;
  for (std::size_t at = text.find("): "); at != std::string::npos; at = text.find("): ", at + 1)) {
    ++failure_lines;
  }
  EXPECT_EQ(failure_lines, failures) << text;
  EXPECT_EQ(Sql(path, "SELECT group_concat(wall_time) FROM trials"), "1.0,1.0,1.0,1.0\n");
}

// Issue 17: to a pipe or a log, plain lines (no "\r") at most every plain_progress_seconds, the
// last one always, and each failed trial on its own line as it happens.
TEST(Campaign, WritesPlainProgressLinesAndFailuresWhenNotATerminal) {
  TempDirectory dir("plain_progress");
  const auto path = dir / "sortie.db";
  const std::int64_t id = NewCampaign(path, 6, 0);
  TrialDatabase database(path);
  std::ostringstream progress;
  double now = 0.0;
  CampaignOptions options;
  options.progress = &progress;
  options.progress_is_terminal = false;
  options.plain_progress_seconds = 5.0;
  options.wall_clock = [&now] { return now += 1.0; };
  const CampaignReport report = RunCampaign(database, id, FakeTrialForTests{}, options);
  const std::string text = progress.str();
  EXPECT_EQ(text.find('\r'), std::string::npos) << text;
  std::istringstream lines(text);
  std::string line;
  int progress_lines = 0, failure_lines = 0;
  std::string last;
  while (std::getline(lines, line)) {
    if (line.find(" trials  ") != std::string::npos) {
      ++progress_lines;
      last = line;
    } else {
      EXPECT_EQ(line.rfind("trial ", 0), 0u) << line;
      ++failure_lines;
    }
  }
  EXPECT_EQ(failure_lines, 6 - report.successes) << text;
  EXPECT_GT(failure_lines, 0) << "seeds 0..5 include a failure: " << text;
  // Three clock readings per trial: fewer lines than trials, but the first and the last.
  EXPECT_GE(progress_lines, 2) << text;
  EXPECT_LT(progress_lines, 6) << text;
  EXPECT_EQ(last.rfind("6/6 trials  ", 0), 0u) << text;
}

// `sortie run` killed with SIGKILL mid-campaign: a child process runs a campaign whose trial 12
// never returns while the other worker keeps logging trials of 2,000 transitions; the parent
// kills it as soon as trial 12 has started, most likely in the middle of a transaction.
TEST(Campaign, SigkillMidCampaignLeavesAnIntactDatabaseThatResumesToTheSameResult) {
  TempDirectory dir("sigkill");
  const auto killed = dir / "killed.db";
  const auto reference = dir / "reference.db";
  constexpr int kTrials = 40;
  constexpr int kBlockedTrial = 12;
  const FakeTrialForTests fake{2000};
  const std::int64_t id = NewCampaign(killed, kTrials, 31);

  int started[2], hold[2];
  ASSERT_EQ(pipe(started), 0);
  ASSERT_EQ(pipe(hold), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(started[0]);
    close(hold[1]);
    TrialDatabase database(killed);
    CampaignOptions options;
    options.jobs = 2;
    RunCampaign(
        database, id,
        [&](int index, std::uint64_t seed) {
          if (index == kBlockedTrial) {
            [[maybe_unused]] const auto w = write(started[1], "s", 1);
            char byte;
            [[maybe_unused]] const auto r = read(hold[0], &byte, 1);  // never returns
          }
          return fake(index, seed);
        },
        options);
    _exit(3);
  }
  close(started[1]);
  close(hold[0]);
  char byte;
  ASSERT_EQ(read(started[0], &byte, 1), 1);
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  close(started[0]);
  close(hold[1]);

  std::vector<int> kept;
  {
    TrialDatabase database(killed);
    EXPECT_EQ(database.IntegrityCheck(), "ok");
    kept = database.FinishedTrials(id);
    // Trials 0..11 were claimed before trial 12; at most one of them was still in flight.
    EXPECT_GE(kept.size(), static_cast<std::size_t>(kBlockedTrial - 1));
    EXPECT_EQ(std::count(kept.begin(), kept.end(), kBlockedTrial), 0);
    for (const int index : kept) {  // each kept trial is complete: all of its rows or none
      const auto stored = database.ReadTrial(id, index);
      ASSERT_TRUE(stored.has_value());
      TrialResult expected = fake(index, TrialSeed(31, index));
      expected.wall_time = stored->result.wall_time;
      EXPECT_EQ(stored->result, expected) << "trial " << index;
    }
    RecordingTrial trial(fake);
    CampaignOptions options;
    options.jobs = 2;
    const CampaignReport report = RunCampaign(database, id, trial.Function(), options);
    EXPECT_EQ(report.status, CampaignReport::Status::kComplete);
    EXPECT_EQ(report.trials_before + report.trials_run, kTrials);
    std::multiset<int> missing = Range(0, kTrials);
    for (const int index : kept) missing.erase(index);
    EXPECT_EQ(trial.Indices(), missing);
  }
  {
    const std::int64_t same_id = NewCampaign(reference, kTrials, 31);
    TrialDatabase database(reference);
    RunCampaign(database, same_id, fake);
  }
  EXPECT_EQ(DumpDatabase(killed), DumpDatabase(reference));
}

}  // namespace
}  // namespace sortie::app
