// `--realtime` and `--monitor` never change a trial's result: the same seed gives the same trace
// whether the trial runs as fast as it can, paced against the wall clock, or watched.
#include <gtest/gtest.h>

#include <sstream>

#include "app/cli/run_support.h"
#include "app/trials/trial_runner.h"
#include "app/trials/trial_watcher.h"

namespace sortie::app {
namespace {

const std::string kMissions = std::string(SORTIE_SOURCE_DIR) + "/missions/";

struct Loaded {
  LoadedRun run;
  TrialSetup setup;
};

std::unique_ptr<Loaded> LoadPickPlace() {
  auto loaded = std::make_unique<Loaded>();
  std::ostringstream err;
  const bool ok = LoadRun(kMissions + "pick_place.mission", "", "", err, &loaded->run);
  EXPECT_TRUE(ok) << err.str();
  if (!ok) return nullptr;
  TrialSetup& setup = loaded->setup;
  setup.model = &*loaded->run.check.result.model;
  setup.vocabulary = &*loaded->run.check.vocabulary;
  setup.world = loaded->run.world;
  setup.octree = loaded->run.octree;
  setup.operator_script = LegacyDefaultOperatorScript(*setup.model);
  setup.max_sim_time = 6.0;  // take-off and the first seconds of the search
  return loaded;
}

// Counts what the runner hands a watcher.
class CountingWatcher final : public TrialWatcher {
 public:
  void Attach(dsl::Engine& engine) override {
    ++attached;
    started_before_attach = engine.started();
  }
  void OnTick(const TrialTick& tick) override {
    EXPECT_GT(tick.time, last_time);
    last_time = tick.time;
    ++ticks;
  }
  int attached = 0;
  bool started_before_attach = true;
  int ticks = 0;
  double last_time = -1.0;
};

TEST(TrialPacing, APacedTrialHasTheSameTraceAsAnUnpacedOne) {
  const auto loaded = LoadPickPlace();
  ASSERT_TRUE(loaded);
  const TrialResult fast = RunTrial(loaded->setup, 7);
  loaded->setup.realtime_factor = 30.0;  // 6 s of simulated time in 0.2 s of wall time
  const TrialResult paced = RunTrial(loaded->setup, 7);
  ASSERT_GT(fast.trace.size(), 3u);
  EXPECT_EQ(paced.trace, fast.trace);
  EXPECT_EQ(paced.sim_time, fast.sim_time);
  EXPECT_EQ(paced.final_state, fast.final_state);
}

TEST(TrialPacing, AWatchedTrialHasTheSameTraceAndTheWatcherSeesEveryTick) {
  const auto loaded = LoadPickPlace();
  ASSERT_TRUE(loaded);
  const TrialResult alone = RunTrial(loaded->setup, 7);
  CountingWatcher watcher;
  loaded->setup.watcher = &watcher;
  const TrialResult watched = RunTrial(loaded->setup, 7);
  EXPECT_EQ(watched.trace, alone.trace);
  EXPECT_EQ(watcher.attached, 1);
  EXPECT_FALSE(watcher.started_before_attach);
  // One call per state-machine tick (50 Hz) over the simulated time.
  EXPECT_NEAR(watcher.ticks, watched.sim_time * loaded->setup.model->tick_hz, 1.0);
}

}  // namespace
}  // namespace sortie::app
