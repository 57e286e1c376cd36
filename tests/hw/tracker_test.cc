// The marker memory every tracker shares (hw/tracker.h): last poses with their ages, forgetting
// after forget_after_s, and health from the time of the last frame.
#include "hw/tracker.h"

#include <gtest/gtest.h>

namespace sortie::hw {
namespace {

Eigen::Isometry3d At(double x) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, 0.0, 1.0);
  return pose;
}

TEST(MarkerMemoryTest, ListsTheLastPoseOfEachMarkerByIdWithItsAgeAndForgetsAfterForgetAfter) {
  MarkerMemory memory({.frame_timeout_s = 0.5, .forget_after_s = 1.0}, "no frames");
  memory.OnFrame(1.0);
  memory.Saw(7, At(0.1), 1.0);
  memory.Saw(3, At(0.2), 1.0);
  memory.OnFrame(1.5);
  memory.Saw(7, At(0.3), 1.5);  // seen again: the newer pose, the age from now

  TrackerOutput output = memory.Output(1.75);
  EXPECT_TRUE(output.healthy);
  EXPECT_EQ(output.time_s, 1.75);
  ASSERT_EQ(output.markers.size(), 2u);
  EXPECT_EQ(output.markers[0].id, 3);  // ascending id
  EXPECT_EQ(output.markers[1].id, 7);
  EXPECT_DOUBLE_EQ(output.markers[0].age_s, 0.75);
  EXPECT_DOUBLE_EQ(output.markers[1].age_s, 0.25);
  EXPECT_DOUBLE_EQ(output.markers[1].pose_in_camera.translation().x(), 0.3);

  memory.OnFrame(2.25);          // frames keep coming, marker 3 is hidden
  output = memory.Output(2.25);  // 3: 1.25 s unseen > 1.0; 7: 0.75 s
  EXPECT_TRUE(output.healthy);
  ASSERT_EQ(output.markers.size(), 1u);
  EXPECT_EQ(output.markers[0].id, 7);
  EXPECT_NE(memory.Output(2.5).Find(7), nullptr);    // unseen for exactly forget_after_s: kept
  EXPECT_EQ(memory.Output(2.625).Find(7), nullptr);  // longer: dropped
}

TEST(MarkerMemoryTest, HealthyUntilFrameTimeoutAfterTheLastFrameThenNotRespondingWithItsReason) {
  MarkerMemory memory({.frame_timeout_s = 0.5, .forget_after_s = 5.0}, "no test frames");
  EXPECT_FALSE(memory.Output(0.0).healthy);  // no frame yet
  EXPECT_EQ(memory.Status(0.0).health, DriverHealth::kNotResponding);

  memory.OnFrame(1.0);
  EXPECT_TRUE(memory.Output(1.5).healthy);  // at the timeout: still healthy
  const DriverStatus ok = memory.Status(1.5);
  EXPECT_EQ(ok.health, DriverHealth::kOk);
  EXPECT_EQ(ok.last_update_s, 1.0);
  EXPECT_EQ(ok.reason, "");

  memory.Saw(4, At(0.0), 1.0);
  const TrackerOutput stale = memory.Output(1.6);
  EXPECT_FALSE(stale.healthy);
  ASSERT_NE(stale.Find(4), nullptr);  // the marker is remembered; the output is what is invalid
  const DriverStatus silent = memory.Status(1.6);
  EXPECT_EQ(silent.health, DriverHealth::kNotResponding);
  EXPECT_EQ(silent.last_update_s, 1.0);
  EXPECT_EQ(silent.reason, "no test frames");
}

}  // namespace
}  // namespace sortie::hw
