// The simulated camera's planar PnP (hw/sim/planar_pnp.h): IPPE's two candidates refined by
// Gauss-Newton, the lower-error one chosen, implausible and degenerate views rejected.
#include "hw/sim/planar_pnp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hw/sim/random_stream.h"
#include "tests/hw/sim/plant_camera.h"

namespace sortie::hw::sim {
namespace {

using testing::PlantCameraIntrinsics;

// A marker facing the camera (its z axis against the optical axis), tilted by `tilt_rad` about
// `axis`, its centre at `centre` (camera frame).
Eigen::Isometry3d FacingPose(double tilt_rad, const Eigen::Vector3d& axis,
                             const Eigen::Vector3d& centre) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(tilt_rad, axis.normalized()) *
                   Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = centre;
  return pose;
}

std::array<Eigen::Vector2d, 4> Project(const Eigen::Isometry3d& pose, double size_m,
                                       const PinholeIntrinsics& k) {
  std::array<Eigen::Vector2d, 4> pixels;
  const std::array<Eigen::Vector3d, 4> corners = MarkerCorners(size_m);
  for (int i = 0; i < 4; ++i) pixels[i] = *k.Project(pose * corners[i]);
  return pixels;
}

// RMS over the corners of the reprojection error, computed here rather than read from the solver.
double RmsError(const Eigen::Isometry3d& pose, double size_m, const PinholeIntrinsics& k,
                const std::array<Eigen::Vector2d, 4>& pixels) {
  const std::array<Eigen::Vector2d, 4> projected = Project(pose, size_m, k);
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) sum += (projected[i] - pixels[i]).squaredNorm();
  return std::sqrt(sum / 4.0);
}

double RotationAngle(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// Noise-free corners of 500 seeded random poses (marker 3–20 cm, 0.2–4 m, tilted up to 1.2 rad
// in any direction, anywhere in the image): the pose comes back to 1e-9 m and 1e-9 rad.
TEST(PlanarPnp, RecoversRandomPosesFromExactCorners) {
  const PinholeIntrinsics k = PlantCameraIntrinsics();
  RandomStream random(1, "planar_pnp_test");
  int solved_count = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const double size = random.Uniform(0.03, 0.2);
    const double z = random.Uniform(0.2, 4.0);
    const Eigen::Isometry3d truth = FacingPose(
        random.Uniform(0.0, 1.2),
        Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal()),
        Eigen::Vector3d(random.Uniform(-0.4, 0.4) * z, random.Uniform(-0.3, 0.3) * z, z));
    const std::array<Eigen::Vector2d, 4> pixels = Project(truth, size, k);
    const std::optional<Eigen::Isometry3d> solved = SolvePlanarPnp(pixels, size, k);
    ASSERT_TRUE(solved.has_value()) << "trial " << trial;
    EXPECT_LT((solved->translation() - truth.translation()).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT(RotationAngle(*solved, truth), 1e-9) << "trial " << trial;
    ++solved_count;
  }
  EXPECT_EQ(solved_count, 500);
}

// The planar ambiguity: a 5 cm marker 2.5 m away, nearly frontal, with the camera's 0.3 px noise.
// Both IPPE candidates are in front with plausible errors and (in 192 of 200 noise draws) distinct
// tilts, and SolvePlanarPnp
// returns the one whose reprojection error (computed here) is lower. Over 200 noise draws the
// mirror pose is the lower-error one about as often as not (91 times): the ambiguity is in the
// pixels (an 18 px marker, 0.3 px noise), not a solver defect, and the rule picks by the evidence
// there.
TEST(PlanarPnp, AFarFrontalMarkerHasTwoCandidatesAndTheLowerErrorOneIsChosen) {
  const PinholeIntrinsics k = PlantCameraIntrinsics();
  const double size = 0.05;
  const Eigen::Isometry3d truth =
      FacingPose(0.15, Eigen::Vector3d(1.0, 0.3, 0.0), Eigen::Vector3d(0.2, -0.1, 2.5));
  RandomStream random(3, "planar_pnp_ambiguity");
  int mirror_chosen = 0;
  int distinct = 0;
  for (int draw = 0; draw < 200; ++draw) {
    std::array<Eigen::Vector2d, 4> pixels = Project(truth, size, k);
    for (Eigen::Vector2d& p : pixels)
      p += Eigen::Vector2d(random.Normal(0.0, 0.3), random.Normal(0.0, 0.3));
    const std::optional<PlanarPoseCandidates> both = SolvePlanarPnpCandidates(pixels, size, k);
    ASSERT_TRUE(both.has_value()) << "draw " << draw;
    const PlanarPoseCandidate& first = both->candidates[0];
    const PlanarPoseCandidate& second = both->candidates[1];
    ASSERT_TRUE(first.in_front && second.in_front) << "draw " << draw;
    const double first_rms = RmsError(first.pose, size, k, pixels);
    const double second_rms = RmsError(second.pose, size, k, pixels);
    EXPECT_NEAR(first.rms_error_px, first_rms, 1e-9);
    EXPECT_NEAR(second.rms_error_px, second_rms, 1e-9);
    EXPECT_LE(first_rms, second_rms) << "draw " << draw;
    EXPECT_LT(second_rms, 3.0 * 0.3) << "draw " << draw;  // both explain the pixels
    // Same place (to a few cm at 2.5 m); distinct tilts, or (where the noise merges the two
    // minima) the same pose twice.
    EXPECT_LT((first.pose.translation() - second.pose.translation()).norm(), 0.05);
    if (RotationAngle(first.pose, second.pose) > 0.03) ++distinct;

    const std::optional<Eigen::Isometry3d> chosen =
        SolvePlanarPnp(pixels, size, k, PlanarPnpLimits::ForCamera(4.0, 0.3));
    ASSERT_TRUE(chosen.has_value()) << "draw " << draw;
    EXPECT_TRUE(chosen->isApprox(first.pose, 1e-12));
    if (RotationAngle(*chosen, truth) > RotationAngle(second.pose, truth)) ++mirror_chosen;
  }
  EXPECT_GE(distinct, 180);  // 192 of 200
  EXPECT_GT(mirror_chosen, 0);
  EXPECT_LT(mirror_chosen, 200);
}

// Views on which the old solver (DLT homography, SVD, Gauss-Newton from its decomposition; before
// this file's IPPE) converged to a finite pose absurdly far away, as in docs/thesis_comparison.md
// (1.8·10^9 m): found by running it on 45,207 seeded random views of the 5 cm package marker at
// 0.5–4 m with 0.3 px noise, of which 8 went beyond 10 m. The pixels and the true pose of two of
// them (found at 2.6 and 2.4 m; the old solver put them at 7·10^11 and 334 m). IPPE solves both
// within 5 cm and 0.1 rad of the truth (0.5 and 2 cm, 0.013 and 0.021 rad).
TEST(PlanarPnp, ViewsTheOldSolverSentFarAwayAreSolvedNearTheTruth) {
  const PinholeIntrinsics k = PlantCameraIntrinsics();
  struct OldCase {
    double old_distance_m;
    std::array<Eigen::Vector2d, 4> pixels;
    Eigen::Vector3d translation;
    Eigen::Quaterniond rotation;
  };
  const std::array<OldCase, 2> cases = {{
      {7.22e11,
       {Eigen::Vector2d(892.62954855850182, 525.19853525015731),
        Eigen::Vector2d(884.13306751715345, 528.30817273301523),
        Eigen::Vector2d(880.79119865390999, 545.89296178121924),
        Eigen::Vector2d(889.93144330079429, 542.23661700699438)},
       Eigen::Vector3d(0.6731684515823525, 0.063690197274807056, 2.5524960364432165),
       Eigen::Quaterniond(-0.15779874635020621, 0.90173199308514695, -0.027337864436707382,
                          0.40153656055835313)},
      {333.7,
       {Eigen::Vector2d(342.11128012919932, 478.55823471740973),
        Eigen::Vector2d(330.16208692802394, 481.46623346257132),
        Eigen::Vector2d(318.82617097947269, 494.90510622837797),
        Eigen::Vector2d(330.76182425540173, 491.99218719083183)},
       Eigen::Vector3d(-0.78056528216031273, -0.063272971233866118, 2.3594155910909986),
       Eigen::Quaterniond(0.38025588569966734, 0.86596614128090543, 0.070958378961123655,
                          -0.31697478133288476)},
  }};
  for (const OldCase& old : cases) {
    const std::optional<Eigen::Isometry3d> solved =
        SolvePlanarPnp(old.pixels, 0.05, k, PlanarPnpLimits::ForCamera(4.0, 0.3));
    ASSERT_TRUE(solved.has_value()) << old.old_distance_m;
    EXPECT_LT((solved->translation() - old.translation).norm(), 0.05) << old.old_distance_m;
    EXPECT_LT(
        Eigen::AngleAxisd(solved->linear().transpose() * old.rotation.toRotationMatrix()).angle(),
        0.1)
        << old.old_distance_m;
  }
}

// A pose farther than twice the camera's 4 m detection range is rejected: a 20 cm marker 9 m away
// solves exactly without limits, and is "not detected" with the camera's.
TEST(PlanarPnp, APoseBeyondTwiceTheDetectionRangeIsRejected) {
  const PinholeIntrinsics k = PlantCameraIntrinsics();
  const Eigen::Isometry3d far =
      FacingPose(0.3, Eigen::Vector3d::UnitY(), Eigen::Vector3d(0.1, 0.0, 9.0));
  const std::array<Eigen::Vector2d, 4> pixels = Project(far, 0.2, k);
  const std::optional<Eigen::Isometry3d> unlimited = SolvePlanarPnp(pixels, 0.2, k);
  ASSERT_TRUE(unlimited.has_value());
  EXPECT_NEAR(unlimited->translation().z(), 9.0, 1e-6);
  EXPECT_FALSE(SolvePlanarPnp(pixels, 0.2, k, PlanarPnpLimits::ForCamera(4.0, 0.3)).has_value());
  EXPECT_TRUE(SolvePlanarPnp(pixels, 0.2, k, PlanarPnpLimits::ForCamera(4.6, 0.3)).has_value());
}

// Corners that no square can project to (one corner pulled 8 px inwards) have an RMS error far
// above 3 σ for 0.3 px noise: rejected with the camera's limits, solved without.
TEST(PlanarPnp, CornersNoSquareExplainsAreRejectedForThePixelNoise) {
  const PinholeIntrinsics k = PlantCameraIntrinsics();
  const Eigen::Isometry3d pose =
      FacingPose(0.2, Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.0, 0.0, 1.0));
  std::array<Eigen::Vector2d, 4> pixels = Project(pose, 0.06, k);
  const Eigen::Vector2d centre = 0.25 * (pixels[0] + pixels[1] + pixels[2] + pixels[3]);
  pixels[2] += 8.0 * (centre - pixels[2]).normalized();
  const std::optional<PlanarPoseCandidates> both = SolvePlanarPnpCandidates(pixels, 0.06, k);
  ASSERT_TRUE(both.has_value());
  EXPECT_GT(both->candidates[0].rms_error_px, 1.0);
  EXPECT_TRUE(SolvePlanarPnp(pixels, 0.06, k).has_value());
  EXPECT_FALSE(SolvePlanarPnp(pixels, 0.06, k, PlanarPnpLimits::ForCamera(4.0, 0.3)).has_value());
}

// Degenerate input is "not detected", never a crash or a pose: collinear corners (all four, or
// three), repeated corners, NaN or infinite pixels, a zero or NaN size, zero focal length.
TEST(PlanarPnp, DegenerateInputGivesNoPose) {
  const PinholeIntrinsics k = PlantCameraIntrinsics();
  const std::array<Eigen::Vector2d, 4> line = {Eigen::Vector2d(600, 500), Eigen::Vector2d(620, 505),
                                               Eigen::Vector2d(640, 510),
                                               Eigen::Vector2d(660, 515)};
  EXPECT_FALSE(SolvePlanarPnpCandidates(line, 0.05, k).has_value());
  EXPECT_FALSE(SolvePlanarPnp(line, 0.05, k).has_value());
  const std::array<Eigen::Vector2d, 4> three_in_line = {
      Eigen::Vector2d(600, 500), Eigen::Vector2d(620, 500), Eigen::Vector2d(640, 500),
      Eigen::Vector2d(610, 530)};
  EXPECT_FALSE(SolvePlanarPnp(three_in_line, 0.05, k).has_value());
  const std::array<Eigen::Vector2d, 4> one_point = {
      Eigen::Vector2d(600, 500), Eigen::Vector2d(600, 500), Eigen::Vector2d(600, 500),
      Eigen::Vector2d(600, 500)};
  EXPECT_FALSE(SolvePlanarPnp(one_point, 0.05, k).has_value());

  const std::array<Eigen::Vector2d, 4> good =
      Project(FacingPose(0.2, Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.0, 0.0, 1.0)), 0.05, k);
  ASSERT_TRUE(SolvePlanarPnp(good, 0.05, k).has_value());
  for (int i = 0; i < 4; ++i) {
    for (double bad :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      std::array<Eigen::Vector2d, 4> pixels = good;
      pixels[i].y() = bad;
      EXPECT_FALSE(SolvePlanarPnp(pixels, 0.05, k).has_value()) << "corner " << i;
    }
  }
  EXPECT_FALSE(SolvePlanarPnp(good, 0.0, k).has_value());
  EXPECT_FALSE(SolvePlanarPnp(good, std::numeric_limits<double>::quiet_NaN(), k).has_value());
  PinholeIntrinsics blind = k;
  blind.fx = 0.0;
  EXPECT_FALSE(SolvePlanarPnp(good, 0.05, blind).has_value());
}

}  // namespace
}  // namespace sortie::hw::sim
