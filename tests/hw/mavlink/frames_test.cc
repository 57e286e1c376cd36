#include "hw/mavlink/frames.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "controllers/types.h"

namespace sortie::hw::mavlink {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(MavlinkFramesTest, NorthWestUpWorldMapsToNedByFlippingYAndZ) {
  const FrameConvention frames;  // heading 0: W x north
  EXPECT_TRUE(frames.NedFromWorld({1.0, 2.0, 3.0}).isApprox(Eigen::Vector3d(1.0, -2.0, -3.0)));
  EXPECT_TRUE(frames.WorldFromNed({1.0, -2.0, -3.0}).isApprox(Eigen::Vector3d(1.0, 2.0, 3.0)));
}

TEST(MavlinkFramesTest, EastNorthUpWorldWithHeadingNinetyDegrees) {
  const FrameConvention frames{kPi / 2.0};  // W x east, so W y north
  EXPECT_TRUE(frames.NedFromWorld({1.0, 0.0, 0.0}).isApprox(Eigen::Vector3d(0.0, 1.0, 0.0), 1e-12));
  EXPECT_TRUE(frames.NedFromWorld({0.0, 1.0, 0.0}).isApprox(Eigen::Vector3d(1.0, 0.0, 0.0), 1e-12));
  EXPECT_TRUE(
      frames.NedFromWorld({0.0, 0.0, 1.0}).isApprox(Eigen::Vector3d(0.0, 0.0, -1.0), 1e-12));
  // Facing W +x (east) is a MAVLink yaw of +90° (clockwise from north).
  EXPECT_NEAR(frames.NedYawFromWorld(0.0), kPi / 2.0, 1e-12);
  // Facing W +y (north, a left turn in sortie) is MAVLink yaw 0.
  EXPECT_NEAR(frames.NedYawFromWorld(kPi / 2.0), 0.0, 1e-12);
}

TEST(MavlinkFramesTest, NoseDownSortiePitchIsNegativeMavlinkPitchAndRollKeepsItsSign) {
  const FrameConvention frames;
  const Eigen::Vector3d ned = frames.NedEulerFromWorld({0.1, 0.2, 0.3});
  EXPECT_DOUBLE_EQ(ned.x(), 0.1);
  EXPECT_DOUBLE_EQ(ned.y(), -0.2);
  EXPECT_DOUBLE_EQ(ned.z(), -0.3);
  // Positive sortie pitch tilts the thrust axis towards +x (forward), as (6.2) needs.
  const Eigen::Matrix3d r = controllers::RotationFromEuler({0.0, 0.2, 0.0});
  EXPECT_GT((r * Eigen::Vector3d::UnitZ()).x(), 0.0);
  // In NED/FRD the same attitude has the body x axis pointing down (positive NED z): nose down.
  const Eigen::Matrix3d ned_r = frames.NedFrdFromWorldFlu(r);
  EXPECT_GT((ned_r * Eigen::Vector3d::UnitX()).z(), 0.0);
}

TEST(MavlinkFramesTest, EulerMappingAgreesWithTheRotationMatricesForAnyHeading) {
  std::mt19937_64 random(6);
  std::uniform_real_distribution<double> angle(-1.2, 1.2);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    const FrameConvention frames{yaw(random)};
    const Eigen::Vector3d world_euler(angle(random), angle(random), yaw(random));
    const Eigen::Matrix3d world = controllers::RotationFromEuler(world_euler);
    const Eigen::Matrix3d ned = frames.NedFrdFromWorldFlu(world);
    // The matrix is a rotation, and its ZYX angles are the mapped Euler angles.
    EXPECT_NEAR(ned.determinant(), 1.0, 1e-12);
    const Eigen::Matrix3d from_euler =
        controllers::RotationFromEuler(frames.NedEulerFromWorld(world_euler));
    EXPECT_TRUE(ned.isApprox(from_euler, 1e-9)) << i;
    // And back.
    EXPECT_TRUE(frames.WorldFluFromNedFrd(ned).isApprox(world, 1e-9));
    const Eigen::Vector3d back = frames.WorldEulerFromNed(frames.NedEulerFromWorld(world_euler));
    EXPECT_NEAR(back.x(), world_euler.x(), 1e-12);
    EXPECT_NEAR(back.y(), world_euler.y(), 1e-12);
    EXPECT_NEAR(controllers::WrapAngle(back.z() - world_euler.z()), 0.0, 1e-12);
    // Body vectors: v_NED = R_NED v_FRD equals A R_W v_FLU.
    const Eigen::Vector3d v_flu(angle(random), angle(random), angle(random));
    EXPECT_TRUE((ned * FrameConvention::FrdFromFlu(v_flu))
                    .isApprox(frames.NedFromWorld(world * v_flu), 1e-9));
  }
}

TEST(MavlinkFramesTest, MavlinkQuaternionRoundTripsWithPositiveScalar) {
  const Eigen::Matrix3d r = controllers::RotationFromEuler({0.3, -0.4, 2.9});
  const Eigen::Vector4f q = MavlinkQuaternionFromRotation(r);
  EXPECT_GE(q[0], 0.0f);
  EXPECT_TRUE(RotationFromMavlinkQuaternion(q[0], q[1], q[2], q[3]).isApprox(r, 1e-6));
  // A zero quaternion (absent field) reads as identity rather than NaN.
  EXPECT_TRUE(RotationFromMavlinkQuaternion(0, 0, 0, 0).isIdentity());
}

}  // namespace
}  // namespace sortie::hw::mavlink
