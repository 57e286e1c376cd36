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

// A marker at (distance, lateral, 0) facing the camera (its z along world -x, y up).
MarkerInWorld MarkerAt(double distance, double lateral = 0.0, int id = 7) {
  MarkerInWorld marker;
  marker.id = id;
  marker.pose.linear().col(0) = -Eigen::Vector3d::UnitY();
  marker.pose.linear().col(1) = Eigen::Vector3d::UnitZ();
  marker.pose.linear().col(2) = -Eigen::Vector3d::UnitX();
  marker.pose.translation() = Eigen::Vector3d(distance, lateral, 0.0);
  return marker;
}

// A detection of marker `id` at the identity pose.
MarkerDetection Detected(int id) {
  MarkerDetection detection;
  detection.id = id;
  return detection;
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
  tracker.OnFrame(1.0, {Detected(4)});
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
  tracker.OnFrame(1.0, {Detected(4)});
  EXPECT_EQ(tracker.Status(1.4).health, DriverHealth::kOk);
  EXPECT_FALSE(tracker.Output(1.6).healthy);
  EXPECT_EQ(tracker.Status(1.6).health, DriverHealth::kNotResponding);
}

// A 5 cm marker 0.9 m ahead, tilted 0.3 rad off the line of sight (the pre-pick hover of
// missions/pick_place.mission), seen by the plant's pinhole camera for 10 s: IPPE's two
// candidates lie ~0.6 rad apart and, with 0.3 px of corner noise, the mirror fits better in a
// share of frames. The tracker that weighs the evidence over frames reports the true branch in
// every frame; the lower-error rule alone does not.
TEST(ArMarkerTrackerTest, AnAmbiguousPinholeViewIsResolvedOverFramesToTheTrueOrientation) {
  CameraConfig config;
  config.pinhole.enabled = true;
  config.pinhole.pixel_noise_px = 0.3;
  MarkerInWorld marker = MarkerAt(0.9);
  marker.size_m = 0.05;
  marker.pose.linear() =  // tilted back about its horizontal axis, as a package's face is seen
      marker.pose.linear() * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Isometry3d truth = CameraLookingAlongX().inverse() * marker.pose;

  CameraModel camera(config, 11);
  ArMarkerTracker weighing({.corner_noise_px = 0.3});
  ArMarkerTracker lower_error({.corner_noise_px = 0.0});
  int frames = 0, ambiguous = 0, weighed_wrong = 0, lower_error_wrong = 0;
  auto wrong = [&](const ArMarkerTracker& tracker, double t) {
    const TrackerOutput output = tracker.Output(t);  // Find points into it
    const TrackedMarker* seen = output.Find(marker.id);
    return seen == nullptr ||
           Eigen::AngleAxisd(seen->pose_in_camera.linear().transpose() * truth.linear()).angle() >
               0.25;
  };
  for (int i = 0; i < 300; ++i) {
    const double t = i / 30.0;
    const std::vector<MarkerDetection> detections =
        camera.Observe(CameraLookingAlongX(), std::span(&marker, 1), kClear);
    ASSERT_EQ(detections.size(), 1u);
    ++frames;
    if (detections[0].mirror) ++ambiguous;
    weighing.OnFrame(t, detections);
    lower_error.OnFrame(t, detections);
    if (wrong(weighing, t)) ++weighed_wrong;
    if (wrong(lower_error, t)) ++lower_error_wrong;
  }
  EXPECT_EQ(ambiguous, frames);      // both candidates fit within 3 σ in every frame
  EXPECT_GE(lower_error_wrong, 10);  // the mirror wins frames by noise
  EXPECT_EQ(weighed_wrong, 0);
  RecordProperty("lower_error_wrong_frames", lower_error_wrong);
}

}  // namespace
}  // namespace sortie::hw::sim
