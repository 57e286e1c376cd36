#include "hw/tracker.h"

#include <algorithm>
#include <utility>

namespace sortie::hw {

MarkerMemory::MarkerMemory(MarkerMemoryConfig config, std::string_view no_frames_reason)
    : config_(config), no_frames_reason_(no_frames_reason) {}

namespace {

double RotationBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

}  // namespace

void MarkerMemory::Saw(int id, const Eigen::Isometry3d& pose_in_camera, double time_s) {
  last_seen_[id] = Seen{pose_in_camera, time_s, config_.branch_evidence_cap, pose_in_camera};
}

void MarkerMemory::Saw(const MarkerSighting& sighting, double time_s) {
  const double sigma = config_.corner_noise_px;
  if (!sighting.mirror || !(sigma > 0.0)) {
    Saw(sighting.id, sighting.best.pose_in_camera, time_s);
    return;
  }
  // ℓ(a over b): the log-likelihood ratio of two solutions of one view (the class comment).
  auto log_likelihood_ratio = [sigma](const MarkerPoseSolution& a, const MarkerPoseSolution& b) {
    return 2.0 * (b.rms_error_px * b.rms_error_px - a.rms_error_px * a.rms_error_px) /
           (sigma * sigma);
  };
  const MarkerPoseSolution& best = sighting.best;
  const MarkerPoseSolution& mirror = *sighting.mirror;
  const auto track = last_seen_.find(sighting.id);
  if (track == last_seen_.end() || time_s - track->second.time_s > config_.forget_after_s) {
    // A new track: this frame's evidence alone, which favours the lower-error solution.
    last_seen_[sighting.id] =
        Seen{best.pose_in_camera, time_s,
             std::min(log_likelihood_ratio(best, mirror), config_.branch_evidence_cap),
             best.pose_in_camera};
    return;
  }
  Seen& seen = track->second;
  const double to_best = RotationBetween(best.pose_in_camera, seen.branch);
  const double to_mirror = RotationBetween(mirror.pose_in_camera, seen.branch);
  const MarkerPoseSolution* branch = to_mirror < to_best ? &mirror : &best;
  const MarkerPoseSolution* other = branch == &best ? &mirror : &best;
  seen.time_s = time_s;
  if (!(std::min(to_best, to_mirror) < kClearAssociation * std::max(to_best, to_mirror))) {
    // Neither solution is clearly the branch's (they coincide, or the branch lies between them):
    // the frame says nothing about which branch is true. The nearer is reported; the branch and
    // its evidence stay.
    seen.pose_in_camera = branch->pose_in_camera;
    if (branch != &best) ++mirror_reports_;
    return;
  }
  double evidence =
      std::min(seen.evidence + log_likelihood_ratio(*branch, *other), config_.branch_evidence_cap);
  if (evidence < 0.0) {
    std::swap(branch, other);
    evidence = -evidence;
  }
  if (branch != &best) ++mirror_reports_;
  seen.pose_in_camera = branch->pose_in_camera;
  seen.branch = branch->pose_in_camera;
  seen.evidence = evidence;
}

TrackerOutput MarkerMemory::Output(double now_s) const {
  TrackerOutput output;
  output.time_s = now_s;
  output.healthy = now_s - last_frame_s_ <= config_.frame_timeout_s;
  for (const auto& [id, seen] : last_seen_) {
    const double age = now_s - seen.time_s;
    if (age <= config_.forget_after_s) output.markers.push_back({id, seen.pose_in_camera, age});
  }
  return output;
}

DriverStatus MarkerMemory::Status(double now_s) const {
  DriverStatus status;
  status.last_update_s = last_frame_s_;
  if (now_s - last_frame_s_ > config_.frame_timeout_s) {
    status.health = DriverHealth::kNotResponding;
    status.reason = no_frames_reason_;
  }
  return status;
}

}  // namespace sortie::hw
