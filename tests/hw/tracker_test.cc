// The marker memory every tracker shares (hw/tracker.h): last poses with their ages, forgetting
// after forget_after_s, and health from the time of the last frame.
#include "hw/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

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
  EXPECT_TRUE(memory.Output(2.5).Has(7));     // unseen for exactly forget_after_s: kept
  EXPECT_FALSE(memory.Output(2.625).Has(7));  // longer: dropped
}

// Find points into the output's `markers`: it compiles on an output that is kept and not on a
// temporary one (where the pointer would dangle at the end of the statement); Has works on both.
template <typename Output>
concept FindCompilesOn = requires(Output&& output) {
  std::forward<Output>(output).Find(1);
};
template <typename Output>
concept HasCompilesOn = requires(Output&& output) {
  std::forward<Output>(output).Has(1);
};
static_assert(FindCompilesOn<const TrackerOutput&>);
static_assert(!FindCompilesOn<TrackerOutput>);  // a temporary (prvalue/xvalue)
static_assert(!FindCompilesOn<const TrackerOutput>);
static_assert(HasCompilesOn<TrackerOutput>);

TEST(TrackerOutputTest, HasTellsWhetherAMarkerIsTrackedAndFindPointsIntoTheKeptOutput) {
  TrackerOutput output;
  output.markers = {{.id = 2, .age_s = 0.5}, {.id = 5, .age_s = 0.25}};
  EXPECT_TRUE(output.Has(2));
  EXPECT_TRUE(output.Has(5));
  EXPECT_FALSE(output.Has(3));
  ASSERT_EQ(output.Find(5), &output.markers[1]);
  EXPECT_EQ(output.Find(3), nullptr);
  EXPECT_TRUE(TrackerOutput(output).Has(5));  // on a temporary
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

// An ambiguous view (MarkerSighting): the true pose turned by `tilt` about x, its mirror by −tilt.
Eigen::Isometry3d Tilted(double tilt) {
  Eigen::Isometry3d pose = At(0.0);
  pose.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return pose;
}

constexpr double kTilt = 0.28;  // rad: the two solutions lie 0.56 rad apart
constexpr double kSigma = 0.3;  // px

// A sighting of marker 5 with the true pose fitting with `true_rms` and its mirror with
// `mirror_rms`; `best` is whichever fits better, as a pose solver reports them.
MarkerSighting Sighting(double true_rms, double mirror_rms) {
  const MarkerPoseSolution truth{Tilted(kTilt), true_rms};
  const MarkerPoseSolution mirror{Tilted(-kTilt), mirror_rms};
  if (true_rms <= mirror_rms) return {5, truth, mirror};
  return {5, mirror, truth};
}

double TiltOf(const TrackerOutput& output) {
  const TrackedMarker* marker = output.Find(5);
  if (marker == nullptr) return std::nan("");
  return Eigen::AngleAxisd(marker->pose_in_camera.linear()).angle() *
         Eigen::AngleAxisd(marker->pose_in_camera.linear()).axis().x();
}

MarkerMemoryConfig Weighing() {
  return {.frame_timeout_s = 0.5, .forget_after_s = 1.0, .corner_noise_px = kSigma};
}

TEST(MarkerMemoryBranchTest, ATrackKeepsItsBranchThroughFramesInWhichTheMirrorFitsBetter) {
  MarkerMemory memory(Weighing(), "no frames");
  // ℓ per frame = 2 (r_other² − r_branch²) / σ²: truth favoured by 2 (0.4² − 0.15²) / 0.09 ≈ 3.1.
  for (int frame = 0; frame < 5; ++frame) {
    memory.Saw(Sighting(0.15, 0.4), 0.1 * frame);
    EXPECT_NEAR(TiltOf(memory.Output(0.1 * frame)), kTilt, 1e-12);
  }
  // The mirror fits a little better in one frame: the lower-error rule would report
  // it (ℓ ≈ −0.6); the track weighs it against the 5 frames before and keeps the true branch.
  memory.Saw(Sighting(0.3, 0.25), 0.5);
  EXPECT_NEAR(TiltOf(memory.Output(0.5)), kTilt, 1e-12);
  EXPECT_EQ(memory.mirror_reports(), 1u);
}

TEST(MarkerMemoryBranchTest,
     ATrackThatStartedOnTheMirrorChangesToTheBranchThatFitsBetterOverFrames) {
  MarkerMemory memory(Weighing(), "no frames");
  memory.Saw(Sighting(0.3, 0.25), 0.0);  // first sighting: the mirror fits better
  EXPECT_NEAR(TiltOf(memory.Output(0.0)), -kTilt, 1e-12);
  memory.Saw(Sighting(0.15, 0.4), 0.1);  // the truth fits far better: the sum turns
  EXPECT_NEAR(TiltOf(memory.Output(0.1)), kTilt, 1e-12);
  EXPECT_EQ(memory.mirror_reports(), 0u);  // each frame reported its lower-error solution
}

TEST(MarkerMemoryBranchTest, TheBranchFollowsOrientationWhicheverSolutionTheSolverListsFirst) {
  MarkerMemory memory(Weighing(), "no frames");
  memory.Saw(Sighting(0.1, 0.5), 0.0);  // strong evidence for the truth
  // Ten frames in which the mirror is a touch better each time: together they outweigh it, but
  // not before the evidence of the first frame (2 (0.25 − 0.01) / 0.09 ≈ 5.3) is spent.
  int reported_truth = 0;
  for (int frame = 1; frame <= 10; ++frame) {
    memory.Saw(Sighting(0.3, 0.28), 0.1 * frame);  // ℓ ≈ −0.26 per frame for the truth
    if (std::abs(TiltOf(memory.Output(0.1 * frame)) - kTilt) < 1e-12) ++reported_truth;
  }
  EXPECT_EQ(reported_truth, 10);  // 10 × 0.26 ≈ 2.6 < 5.3: still the truth
  for (int frame = 11; frame <= 40; ++frame) memory.Saw(Sighting(0.3, 0.28), 0.1 * frame);
  EXPECT_NEAR(TiltOf(memory.Output(4.0)), -kTilt, 1e-12);  // the evidence turned over
}

TEST(MarkerMemoryBranchTest, EvidenceIsCappedSoALongHeldBranchStillTurnsWithinAFewFrames) {
  MarkerMemoryConfig config = Weighing();
  config.branch_evidence_cap = 20.0;
  MarkerMemory memory(config, "no frames");
  for (int frame = 0; frame < 300; ++frame) memory.Saw(Sighting(0.1, 0.5), 0.01 * frame);
  // Now the mirror is the one that fits (the marker was turned over): ℓ ≈ −5.3 per frame.
  int frames_to_turn = 0;
  for (int frame = 300; frame < 320; ++frame) {
    memory.Saw(Sighting(0.5, 0.1), 0.01 * frame);
    ++frames_to_turn;
    if (std::abs(TiltOf(memory.Output(0.01 * frame)) + kTilt) < 1e-12) break;
  }
  EXPECT_EQ(frames_to_turn, 4);  // 20 / 5.3 = 3.75
}

TEST(MarkerMemoryBranchTest, AForgottenTrackAndAnUnknownNoiseFallBackToTheLowerErrorSolution) {
  MarkerMemory memory(Weighing(), "no frames");
  memory.Saw(Sighting(0.1, 0.5), 0.0);
  memory.Saw(Sighting(0.3, 0.25), 1.5);  // unseen for 1.5 s > forget_after_s: a new track
  EXPECT_NEAR(TiltOf(memory.Output(1.5)), -kTilt, 1e-12);

  MarkerMemory unweighed({.frame_timeout_s = 0.5, .forget_after_s = 1.0}, "no frames");
  unweighed.Saw(Sighting(0.1, 0.5), 0.0);
  unweighed.Saw(Sighting(0.3, 0.25), 0.1);  // σ unknown: no evidence, the lower error
  EXPECT_NEAR(TiltOf(unweighed.Output(0.1)), -kTilt, 1e-12);
  EXPECT_EQ(unweighed.mirror_reports(), 0u);
}

// The solver's two starts can descend into one minimum, between the branches (seen in
// ServoingBehaviours.YawOfVisualServoToMarkerTurnsTheFlownHeading: both 0.24 rad off). Such a
// frame must not hand the branch to whichever solution lies nearer the merged pose next.
TEST(MarkerMemoryBranchTest, AFrameWhoseSolutionsCoincideNeitherMovesTheBranchNorItsEvidence) {
  MarkerMemory memory(Weighing(), "no frames");
  for (int frame = 0; frame < 10; ++frame) memory.Saw(Sighting(0.1, 0.5), 0.03 * frame);
  const MarkerPoseSolution merged{Tilted(-0.05), 0.3};  // nearer the mirror than the truth
  memory.Saw(MarkerSighting{5, merged, merged}, 0.30);
  EXPECT_NEAR(TiltOf(memory.Output(0.30)), -0.05, 1e-12);  // the one pose there is
  memory.Saw(Sighting(0.2, 0.3), 0.33);
  EXPECT_NEAR(TiltOf(memory.Output(0.33)), kTilt, 1e-12);  // the branch is still the truth
}

TEST(MarkerMemoryBranchTest, ASightingWithOneSolutionIsReportedAsItIs) {
  MarkerMemory memory(Weighing(), "no frames");
  memory.Saw(Sighting(0.1, 0.5), 0.0);
  memory.Saw(MarkerSighting{5, {Tilted(-kTilt), 0.2}, std::nullopt}, 0.1);
  EXPECT_NEAR(TiltOf(memory.Output(0.1)), -kTilt, 1e-12);
}

}  // namespace
}  // namespace sortie::hw
