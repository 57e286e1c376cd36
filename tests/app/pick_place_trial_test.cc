// End-to-end trials of the shipped pick-and-place mission on the shipped warehouse world: the
// real checker, interpreter, behaviour library, robot system, simulated drivers and Bullet world.
#include <gtest/gtest.h>

#include <sstream>

#include "app/run_support.h"
#include "app/trial_runner.h"

namespace sortie::app {
namespace {

const std::string kMissions = std::string(SORTIE_SOURCE_DIR) + "/missions/";

struct Loaded {
  LoadedRun run;
  TrialSetup setup;
};

std::unique_ptr<Loaded> Load(const std::string& faults = "") {
  auto loaded = std::make_unique<Loaded>();
  std::ostringstream err;
  const bool ok = LoadRun(kMissions + "pick_place.mission", "",
                          faults.empty() ? "" : kMissions + "faults/" + faults, err, &loaded->run);
  EXPECT_TRUE(ok) << err.str();
  if (!ok) return nullptr;
  TrialSetup& setup = loaded->setup;
  setup.model = &*loaded->run.check.result.model;
  setup.vocabulary = &*loaded->run.check.vocabulary;
  setup.world = loaded->run.world;
  setup.octree = loaded->run.octree;
  setup.faults = loaded->run.faults;
  setup.operator_script = DefaultOperatorScript(*setup.model);
  setup.max_sim_time = 600.0;
  return loaded;
}

std::string Summary(const TrialResult& result) {
  std::ostringstream out;
  out << "outcome " << (result.outcome == TrialOutcome::kSuccess ? "success" : "failure") << " "
      << result.failure_mode << " (" << result.failure_detail << "), placed "
      << result.packages_placed << "/" << result.packages_total << ", sim " << result.sim_time
      << " s\n";
  for (const auto& record : result.trace) {
    if (record.kind == dsl::TraceRecord::Kind::kFired ||
        record.kind == dsl::TraceRecord::Kind::kRejected ||
        record.kind == dsl::TraceRecord::Kind::kNote) {
      out << "  " << record.time << " " << record.from << " " << record.event << " " << record.to
          << " " << record.reason << record.detail << "\n";
    }
  }
  return out.str();
}

TEST(PickPlaceTrial, FaultFreeTrialPlacesEveryPackageInItsOwnSlot) {
  auto loaded = Load();
  ASSERT_TRUE(loaded);
  const TrialResult result = RunTrial(loaded->setup, 1);
  EXPECT_EQ(result.outcome, TrialOutcome::kSuccess) << Summary(result);
  EXPECT_EQ(result.packages_placed, result.packages_total);
  ASSERT_EQ(result.picks.size(), loaded->setup.world.packages.size());
  for (const PickRecord& pick : result.picks) {
    EXPECT_TRUE(pick.success) << pick.object_marker;
    ASSERT_TRUE(pick.pick_time.has_value());
    EXPECT_GT(*pick.pick_time, 0.0);
  }
  ASSERT_TRUE(result.tracking.has_value());
  EXPECT_LT(result.tracking->mae_x, 0.05);
  EXPECT_LT(result.tracking->mae_z, 0.05);
}

}  // namespace
}  // namespace sortie::app
