#include "hw/sim/fault_injector.h"

#include <gtest/gtest.h>

namespace sortie::hw::sim {
namespace {

FaultInjector InjectorFor(const std::string& text, std::uint64_t seed = 1) {
  return FaultInjector(FaultSchedule::Draw(ParseFaultScenario(text, "test.toml"), seed));
}

TEST(FaultInjectorTest, WithoutAScenarioNothingEverStarts) {
  FaultInjector injector;
  EXPECT_FALSE(injector.Enabled());
  for (double t = 0.0; t < 100.0; t += 0.5) EXPECT_TRUE(injector.Advance(t).empty());
  injector.NotifyGripperAttached(3.0);
  injector.NotifyGripperReleased(4.0);
  EXPECT_TRUE(injector.Advance(200.0).empty());
  for (const FaultKind kind : AllFaultKinds()) EXPECT_FALSE(injector.IsActive(kind));
}

TEST(FaultInjectorTest, TimeTriggeredFaultIsActiveExactlyInItsWindow) {
  FaultInjector injector = InjectorFor("[faults.camera_stops]\nwindow = [2, 5]\n");
  EXPECT_TRUE(injector.Advance(1.999).empty());
  EXPECT_FALSE(injector.IsActive(FaultKind::kCameraStops));
  const std::vector<FaultEdge> start = injector.Advance(2.0);
  ASSERT_EQ(start.size(), 1u);
  EXPECT_TRUE(start[0].started);
  EXPECT_DOUBLE_EQ(start[0].time_s, 2.0);
  EXPECT_TRUE(injector.IsActive(FaultKind::kCameraStops));
  const std::vector<FaultEdge> end = injector.Advance(5.0);
  ASSERT_EQ(end.size(), 1u);
  EXPECT_FALSE(end[0].started);
  EXPECT_FALSE(injector.IsActive(FaultKind::kCameraStops));
}

TEST(FaultInjectorTest, DurationShortensTheActiveSpan) {
  FaultInjector injector = InjectorFor("[faults.camera_stops]\nwindow = [2, 50]\nduration_s = 1\n");
  injector.Advance(2.0);
  EXPECT_TRUE(injector.IsActive(FaultKind::kCameraStops));
  injector.Advance(3.0);
  EXPECT_FALSE(injector.IsActive(FaultKind::kCameraStops));
}

TEST(FaultInjectorTest, ZeroProbabilityNeverStarts) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    FaultInjector injector = InjectorFor("[faults.camera_stops]\nprobability = 0\n", seed);
    EXPECT_TRUE(injector.Advance(10.0).empty());
  }
}

TEST(FaultInjectorTest, GripperFaultStartsAfterTheAttachPlusDelayInsideTheWindow) {
  FaultInjector injector =
      InjectorFor("[faults.gripper_fails_to_hold]\nwindow = [5, 100]\ndelay_s = 1.5\n");
  injector.NotifyGripperAttached(2.0);  // before the window: ignored
  EXPECT_TRUE(injector.Advance(10.0).empty());
  injector.NotifyGripperAttached(10.0);
  EXPECT_TRUE(injector.Advance(11.4).empty());
  const std::vector<FaultEdge> edges = injector.Advance(11.5);
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0].kind, FaultKind::kGripperFailsToHold);
  EXPECT_DOUBLE_EQ(edges[0].time_s, 11.5);
  // Once only, unless re-armed.
  injector.NotifyGripperAttached(20.0);
  injector.Advance(30.0);
  injector.Rearm(edges[0].index);
  injector.NotifyGripperAttached(40.0);
  EXPECT_EQ(injector.Advance(41.5).size(), 1u);
}

TEST(FaultInjectorTest, MisplacementStartsOnRelease) {
  FaultInjector injector = InjectorFor("[faults.object_misplaced_on_shelf]\n");
  injector.NotifyGripperAttached(1.0);
  EXPECT_TRUE(injector.Advance(5.0).empty());
  injector.NotifyGripperReleased(6.0);
  const std::vector<FaultEdge> edges = injector.Advance(6.0);
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0].kind, FaultKind::kObjectMisplacedOnShelf);
}

TEST(FaultInjectorTest, RecordsWhatWasDone) {
  FaultInjector injector = InjectorFor("[faults.battery_sag]\nwindow = [1, inf]\n");
  for (const FaultEdge& edge : injector.Advance(1.0)) injector.Record(1.0, edge, "dropped");
  ASSERT_EQ(injector.Log().size(), 1u);
  EXPECT_EQ(injector.Log()[0].key, "faults.battery_sag");
  EXPECT_EQ(injector.Log()[0].detail, "dropped");
}

}  // namespace
}  // namespace sortie::hw::sim
