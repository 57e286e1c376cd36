#include "hw/sim/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hw/sim/ar_marker_tracker.h"

namespace sortie::hw::sim {
namespace {

// A camera at the origin looking along world +x (optical z = +x, x = -y, y = -z).
Eigen::Isometry3d CameraLookingAlongX() {
  Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();
  camera.linear().col(0) = -Eigen::Vector3d::UnitY();
  camera.linear().col(1) = -Eigen::Vector3d::UnitZ();
  camera.linear().col(2) = Eigen::Vector3d::UnitX();
  return camera;
}

// A marker at (distance, lateral, 0) facing the camera (its z along world -x).
MarkerInWorld MarkerAt(double distance, double lateral = 0.0, int id = 7) {
  MarkerInWorld marker;
  marker.id = id;
  marker.pose.linear().col(0) = Eigen::Vector3d::UnitY();
  marker.pose.linear().col(1) = Eigen::Vector3d::UnitZ();
  marker.pose.linear().col(2) = -Eigen::Vector3d::UnitX();
  marker.pose.translation() = Eigen::Vector3d(distance, lateral, 0.0);
  return marker;
}

const LineOfSightFunction kClear = [](const Eigen::Vector3d&, const Eigen::Vector3d&) {
  return true;
};

TEST(CameraModelTest, FramesAreDueThirtyTimesPerSecond) {
  CameraModel camera(CameraConfig{}, 1);
  int frames = 0;
  for (int i = 0; i < 10000; ++i) frames += camera.FrameDue(i * 1e-3) ? 1 : 0;  // [0, 10) s
  EXPECT_EQ(frames, 300);
}

TEST(CameraModelTest, FieldOfViewRangeAndFacingDecideVisibility) {
  const CameraModel camera(CameraConfig{}, 1);
  const Eigen::Isometry3d eye = CameraLookingAlongX();
  EXPECT_TRUE(camera.InView(eye, MarkerAt(1.0)));
  EXPECT_FALSE(camera.InView(eye, MarkerAt(-1.0)));  // behind
  EXPECT_FALSE(camera.InView(eye, MarkerAt(5.0)));   // beyond 4 m
  EXPECT_FALSE(camera.InView(eye, MarkerAt(0.05)));  // closer than the minimum
  // Horizontal half-FOV 0.6 rad: tan(0.6) = 0.684 at 1 m.
  EXPECT_TRUE(camera.InView(eye, MarkerAt(1.0, 0.6)));
  EXPECT_FALSE(camera.InView(eye, MarkerAt(1.0, 0.68)));
  MarkerInWorld turned_away = MarkerAt(1.0);
  turned_away.pose.linear() = -turned_away.pose.linear();
  turned_away.pose.linear().col(1) = -turned_away.pose.linear().col(1);
  EXPECT_FALSE(camera.InView(eye, turned_away));
}

TEST(CameraModelTest, OccludedMarkerIsNotDetected) {
  CameraModel camera(CameraConfig{}, 1);
  const MarkerInWorld marker = MarkerAt(1.0);
  EXPECT_EQ(camera.Observe(CameraLookingAlongX(), {&marker, 1}, kClear).size(), 1u);
  const LineOfSightFunction blocked = [](const Eigen::Vector3d&, const Eigen::Vector3d& to) {
    return to.y() < 0.0;  // something hides the left half
  };
  EXPECT_TRUE(camera.Observe(CameraLookingAlongX(), {&marker, 1}, blocked).empty());
}

TEST(CameraModelTest, DetectedPoseIsInTheOpticalFrameWithNoiseGrowingWithDistance) {
  CameraConfig config;
  config.orientation_noise_rad = 0.0;
  auto spread_at = [&](double distance) {
    CameraModel camera(config, 9);
    const MarkerInWorld marker = MarkerAt(distance);
    double sum = 0.0, sum_sq = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const auto detections = camera.Observe(CameraLookingAlongX(), {&marker, 1}, kClear);
      const double z = detections.at(0).pose_in_camera.translation().z();
      sum += z;
      sum_sq += (z - distance) * (z - distance);
    }
    EXPECT_NEAR(sum / n, distance, 1e-3);
    return std::sqrt(sum_sq / n);
  };
  EXPECT_NEAR(spread_at(1.0), 0.001 + 0.004, 2e-4);
  EXPECT_NEAR(spread_at(3.0), 0.001 + 0.004 * 9.0, 1e-3);
}

TEST(ArMarkerTrackerTest, ReportsAgeAndForgetsMarkersNotSeen) {
  ArMarkerTracker tracker;
  EXPECT_FALSE(tracker.Output(0.0).healthy);
  tracker.OnFrame(1.0, {MarkerDetection{4, Eigen::Isometry3d::Identity()}});
  TrackerOutput output = tracker.Output(1.2);
  EXPECT_TRUE(output.healthy);
  ASSERT_NE(output.Find(4), nullptr);
  EXPECT_NEAR(output.Find(4)->age_s, 0.2, 1e-12);
  tracker.OnFrame(1.9, {});
  output = tracker.Output(2.1);
  EXPECT_TRUE(output.healthy);
  EXPECT_EQ(output.Find(4), nullptr);  // unseen for 1.1 s > forget_after_s
}

TEST(ArMarkerTrackerTest, NoFramesMakesTheOutputInvalid) {
  ArMarkerTracker tracker;
  tracker.OnFrame(1.0, {MarkerDetection{4, Eigen::Isometry3d::Identity()}});
  EXPECT_EQ(tracker.Status(1.4).health, DriverHealth::kOk);
  EXPECT_FALSE(tracker.Output(1.6).healthy);
  EXPECT_EQ(tracker.Status(1.6).health, DriverHealth::kNotResponding);
}

}  // namespace
}  // namespace sortie::hw::sim
