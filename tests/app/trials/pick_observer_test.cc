// The picking phase of Table 6.3 read from a trace's behaviour notes (PickingIntervals).
#include "app/trials/pick_observer.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace sortie::app {
namespace {

dsl::TraceRecord Note(double time, std::string name, std::string detail) {
  dsl::TraceRecord record;
  record.kind = dsl::TraceRecord::Kind::kNote;
  record.time = time;
  record.event = std::move(name);
  record.detail = std::move(detail);
  return record;
}

dsl::TraceRecord Fired(double time) {
  dsl::TraceRecord record;
  record.kind = dsl::TraceRecord::Kind::kFired;
  record.time = time;
  record.event = "Completed";
  return record;
}

TEST(PickingIntervals, EachAttemptRunsFromItsServoUntilHeldOrGivenUp) {
  const std::vector<dsl::TraceRecord> trace = {
      Note(1.0, "go_home", "(0, 0, 1)"),
      Note(2.0, "visual_servo_pre_pick", "marker 3 effector (1, 0, 0.7) body (0.5, 0, 1)"),
      Fired(10.0),                                                   // PrePick --Completed--> Pick
      Note(20.0, "abort_controllers", "hovering on the autopilot"),  // the attempt timed out
      Note(20.0, "go_home", "(0, 0, 1)"),                            // the retreat: not picking
      Note(30.0, "visual_servo_pre_pick", "refused: no package marker in view"),
      Note(31.0, "visual_servo_pre_pick", "marker 3 effector (1, 0, 0.7) body (0.5, 0, 1)"),
      Note(40.5, "gripper_engaged", "package 3"),
      Note(60.0, "gripper_release", "accepted"),  // carrying and placing: not
      Note(70.0, "visual_servo_pre_pick", "marker 4 effector (1, 0, 0.7) body (0.5, 0, 1)"),
      Fired(75.0),  // the trial ends mid-attempt
  };
  const std::vector<TimeInterval> intervals = PickingIntervals(trace);
  ASSERT_EQ(intervals.size(), 3u);
  EXPECT_DOUBLE_EQ(intervals[0].begin, 2.0);
  EXPECT_DOUBLE_EQ(intervals[0].end, 20.0);
  EXPECT_DOUBLE_EQ(intervals[1].begin, 31.0);
  EXPECT_DOUBLE_EQ(intervals[1].end, 40.5);
  EXPECT_DOUBLE_EQ(intervals[2].begin, 70.0);
  EXPECT_DOUBLE_EQ(intervals[2].end, 75.0);
}

TEST(PickingIntervals, ATraceWithoutAnAcceptedServoHasNoPickingPhase) {
  const std::vector<dsl::TraceRecord> trace = {
      Note(1.0, "visual_servo_pre_pick", "refused: no package marker in view"),
      Note(2.0, "gripper_engaged", "package 3"),
  };
  EXPECT_TRUE(PickingIntervals(trace).empty());
  EXPECT_TRUE(PickingIntervals({}).empty());
}

// The pick cycles (PicksFromTrace): attempts count only pokes that moved, a refused release
// places nothing, and a gripper_engaged the world does not back (held_physically) is no pick.
TEST(PicksFromTrace, RefusedPokesAndReleasesAreNotAttemptsOrPlacements) {
  world::WorldDescription world;
  world::Package package;
  package.marker_id = 11;
  world.packages.push_back(package);
  const std::vector<dsl::TraceRecord> trace = {
      Note(5.0, "visual_servo_pre_pick", "marker 11 effector (1, 2, 0.8)"),
      Note(8.0, "poke_grasp", "refused: marker 11 not in view"),
      Note(9.0, "poke_grasp", "plate (1, 2, 0.8)"),
      Note(12.0, "gripper_engaged", "package 11"),
      Note(30.0, "gripper_release", "refused: package 11 still held: not_responding"),
      Note(31.0, "gripper_release", "package 11 released: accepted")};
  const std::vector<PickRecord> picks = PicksFromTrace(trace, world);
  ASSERT_EQ(picks.size(), 1u);
  EXPECT_EQ(picks[0].attempts, 1);
  EXPECT_EQ(picks[0].pick_time, std::optional<double>(7.0));
  EXPECT_EQ(picks[0].place_time, std::optional<double>(26.0));  // the accepted release

  // A switch that reported a plate the world never had against the face: no pick, no place.
  const std::vector<PickRecord> unbacked =
      PicksFromTrace(trace, world, [](double, int) { return false; });
  ASSERT_EQ(unbacked.size(), 1u);
  EXPECT_FALSE(unbacked[0].pick_time);
  EXPECT_FALSE(unbacked[0].place_time);
}

}  // namespace
}  // namespace sortie::app
