// The camera path over MAVLink (hw/mavlink/marker_targets.h): a detected marker as LANDING_TARGET
// in the body FRD frame and back, and the tracker that reads them.
#include "hw/mavlink/marker_targets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hw/mavlink/codec.h"
#include "hw/mavlink/protocol.h"

namespace sortie::hw::mavlink {
namespace {

Eigen::Isometry3d Pose(const Eigen::Vector3d& position, double roll, double pitch, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = position;
  return pose;
}

// A forward-looking camera: optical z along body x, optical x along body -y (right), optical y
// along body -z (down); 10 cm ahead of the centre.
Eigen::Isometry3d ForwardCamera() {
  Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();
  camera.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  camera.translation() = Eigen::Vector3d(0.1, 0.0, 0.0);
  return camera;
}

void ExpectPoseNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tolerance) {
  EXPECT_LT((a.translation() - b.translation()).norm(), tolerance)
      << a.translation().transpose() << " vs " << b.translation().transpose();
  EXPECT_LT((a.linear() - b.linear()).norm(), tolerance);
}

TEST(LandingTargetTest, AMarkerGoesOutInTheBodyFrdFrameWithItsImageOffset) {
  // 1 m along the view, 0.2 m to the camera's right (optical +x), i.e. body y = -0.2 (FLU).
  const Eigen::Isometry3d in_camera = Pose(Eigen::Vector3d(0.2, 0.0, 1.0), 0.1, -0.2, 0.3);
  const auto target = LandingTargetFromMarker(7, in_camera, ForwardCamera(), 0.05, 12.5);
  ASSERT_TRUE(target.has_value());
  EXPECT_EQ(target->target_num, 7);
  EXPECT_EQ(target->frame, kFrameBodyFrd);
  EXPECT_EQ(target->position_valid, 1);
  EXPECT_EQ(target->type, kLandingTargetVisionFiducial);
  EXPECT_EQ(target->time_usec, 12'500'000u);
  // FRD: x forward 1.1 m, y right +0.2 m, z down 0.
  EXPECT_NEAR(target->x, 1.1, 1e-6);
  EXPECT_NEAR(target->y, 0.2, 1e-6);
  EXPECT_NEAR(target->z, 0.0, 1e-6);
  EXPECT_NEAR(target->angle_x, std::atan2(0.2, 1.0), 1e-6);
  EXPECT_NEAR(target->angle_y, 0.0, 1e-6);
  EXPECT_NEAR(target->distance, std::hypot(0.2, 1.0), 1e-6);
  EXPECT_NEAR(target->size_x, 2.0 * std::atan2(0.025, std::hypot(0.2, 1.0)), 1e-6);

  const auto in_body = MarkerInBodyFromLandingTarget(*target);
  ASSERT_TRUE(in_body.has_value());
  ExpectPoseNear(*in_body, ForwardCamera() * in_camera, 1e-5);
}

TEST(LandingTargetTest, OnlyByteIdsGoOutAndInvalidOrMalformedTargetsAreNotPoses) {
  EXPECT_FALSE(LandingTargetFromMarker(256, Eigen::Isometry3d::Identity(),
                                       Eigen::Isometry3d::Identity(), 0.05, 0.0)
                   .has_value());
  EXPECT_FALSE(LandingTargetFromMarker(-1, Eigen::Isometry3d::Identity(),
                                       Eigen::Isometry3d::Identity(), 0.05, 0.0)
                   .has_value());
  const LandingTarget empty = EmptyFrameLandingTarget(1.0);
  EXPECT_EQ(empty.position_valid, 0);
  EXPECT_FALSE(MarkerInBodyFromLandingTarget(empty).has_value());

  LandingTarget target = *LandingTargetFromMarker(3, Pose(Eigen::Vector3d(0, 0, 1), 0, 0, 0),
                                                  ForwardCamera(), 0.05, 1.0);
  LandingTarget bad = target;
  bad.x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(MarkerInBodyFromLandingTarget(bad).has_value());
  bad = target;
  bad.q = {0.0f, 0.0f, 0.0f, 0.0f};  // not a rotation
  EXPECT_FALSE(MarkerInBodyFromLandingTarget(bad).has_value());
  bad = target;
  bad.frame = kFrameLocalNed;  // not the frame the tracker reads
  EXPECT_FALSE(MarkerInBodyFromLandingTarget(bad).has_value());
  bad = target;
  bad.position_valid = 2;  // MAV_BOOL: neither 0 nor 1 is invalid
  EXPECT_FALSE(MarkerInBodyFromLandingTarget(bad).has_value());
}

TEST(LandingTargetTest, SurvivesTheWireIncludingItsExtensionFields) {
  EXPECT_EQ(ComputedCrcExtra<LandingTarget>(), 200);  // common.xml's LANDING_TARGET
  EXPECT_EQ(MinPayloadLength<LandingTarget>(), 30u);
  EXPECT_EQ(MaxPayloadLength<LandingTarget>(), 60u);
  const LandingTarget target = *LandingTargetFromMarker(
      42, Pose(Eigen::Vector3d(-0.1, 0.05, 0.8), 0.0, 0.1, -0.2), ForwardCamera(), 0.05, 3.25);
  const auto bytes = EncodeMessage(target, FrameHeader{0, 1, 1, 0});
  FrameParser parser;
  std::optional<AnyMessage> received;
  parser.Feed(bytes, [&](const Frame& frame) { received = DecodeMessage(frame); });
  ASSERT_TRUE(received.has_value());
  const auto* decoded = std::get_if<LandingTarget>(&*received);
  ASSERT_NE(decoded, nullptr);
  EXPECT_EQ(decoded->target_num, 42);
  EXPECT_EQ(decoded->position_valid, 1);
  EXPECT_EQ(decoded->time_usec, target.time_usec);
  EXPECT_EQ(decoded->q, target.q);
  EXPECT_EQ(decoded->x, target.x);
}

TEST(LandingTargetTrackerTest, HealthyWhileFramesArriveAndAHiddenMarkerAgesThenDropsOut) {
  LandingTargetTrackerConfig config;
  config.camera_in_body = ForwardCamera();
  config.frame_timeout_s = 0.5;
  config.forget_after_s = 1.0;
  LandingTargetTracker tracker(config);
  tracker.SetTime(0.0);
  EXPECT_FALSE(tracker.Output().healthy);
  EXPECT_EQ(tracker.Status().health, DriverHealth::kNotResponding);

  const Eigen::Isometry3d in_camera = Pose(Eigen::Vector3d(0.1, -0.05, 0.9), 0.0, 0.2, 0.1);
  tracker.OnLandingTarget(*LandingTargetFromMarker(5, in_camera, ForwardCamera(), 0.05, 0.0), 1.0);
  TrackerOutput output = tracker.Output();
  EXPECT_TRUE(output.healthy);
  ASSERT_NE(output.Find(5), nullptr);
  ExpectPoseNear(output.Find(5)->pose_in_camera, in_camera, 1e-5);
  EXPECT_EQ(output.Find(5)->age_s, 0.0);

  // Frames without the marker: still healthy, the marker ages, then is forgotten.
  for (double t = 1.1; t <= 2.05; t += 0.1) {
    tracker.OnLandingTarget(EmptyFrameLandingTarget(t), t);
  }
  tracker.SetTime(2.05);
  output = tracker.Output();
  EXPECT_TRUE(output.healthy);
  EXPECT_EQ(output.Find(5), nullptr);
  // No frames at all: not responding.
  tracker.SetTime(2.7);
  EXPECT_FALSE(tracker.Output().healthy);
  EXPECT_EQ(tracker.Status().health, DriverHealth::kNotResponding);
  EXPECT_EQ(tracker.sightings(), 1u);
}

TEST(LandingTargetTrackerTest, AReceiverWithItsOwnMountingSeesTheSameMarkerInTheBody) {
  // The vehicle's camera looks forward; the receiver is told a camera pitched down 30 degrees:
  // the pose in its optical frame differs, the pose in the body does not.
  LandingTargetTrackerConfig config;
  config.camera_in_body = ForwardCamera();
  config.camera_in_body.linear() =
      Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      config.camera_in_body.linear();
  LandingTargetTracker tracker(config);
  const Eigen::Isometry3d in_camera = Pose(Eigen::Vector3d(0.0, 0.1, 1.2), 0.1, 0.0, 0.0);
  LandingTarget target = *LandingTargetFromMarker(9, in_camera, ForwardCamera(), 0.05, 0.0);
  tracker.OnLandingTarget(target, 0.0);
  target.q = {std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f, 0.0f};
  tracker.OnLandingTarget(target, 0.01);  // malformed: dropped, counted
  EXPECT_EQ(tracker.dropped(), 1u);
  const TrackerOutput output = tracker.Output();  // Find points into it
  const TrackedMarker* marker = output.Find(9);
  ASSERT_NE(marker, nullptr);
  ExpectPoseNear(tracker.CameraInBody() * marker->pose_in_camera, ForwardCamera() * in_camera,
                 1e-5);
}

}  // namespace
}  // namespace sortie::hw::mavlink
