// An object tracker (§6.2.2 "Trackers"): the AR-marker tracker over the onboard camera. Its
// output is a list of tracked marker IDs with their poses, plus a health flag on the validity of
// the output, which the state machine's guards read (tracking lost, marker visible).
//
// Frames: marker poses are in the camera's optical frame (z along the view direction, x right,
// y down; metres, radians), as the AR tracker measures them; CameraInBody() maps them to the body
// frame. Ages are seconds on the caller's clock.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string_view>
#include <vector>

#include "hw/driver_status.h"

namespace sortie::hw {

struct TrackedMarker {
  int id = 0;
  Eigen::Isometry3d pose_in_camera = Eigen::Isometry3d::Identity();  // marker frame, z out of it
  double age_s = 0.0;  // time since the marker was last seen
};

struct TrackerOutput {
  double time_s = 0.0;
  // Valid output: the camera delivers frames. A marker not seen for a while is dropped from
  // `markers`; healthy with an empty list means "nothing in view".
  bool healthy = false;
  std::vector<TrackedMarker> markers;  // ascending id

  // The marker with `id`, nullptr when absent. The pointer is into `markers`, so Find is only
  // for an output that outlives it: on a temporary (`tracker.Output().Find(id)`) it does not
  // compile; ask Has, or keep the output in a variable.
  const TrackedMarker* Find(int id) const& {
    for (const TrackedMarker& marker : markers) {
      if (marker.id == id) return &marker;
    }
    return nullptr;
  }
  const TrackedMarker* Find(int id) const&& = delete;
  // Whether the marker with `id` is tracked; usable on a temporary.
  bool Has(int id) const { return Find(id) != nullptr; }
};

class Tracker {
 public:
  virtual ~Tracker() = default;

  virtual TrackerOutput Output() const = 0;
  virtual DriverStatus Status() const = 0;
  virtual Eigen::Isometry3d CameraInBody() const = 0;
};

// One pose of a planar marker solved from its four image corners, with how well it fits them.
struct MarkerPoseSolution {
  Eigen::Isometry3d pose_in_camera = Eigen::Isometry3d::Identity();
  double rms_error_px = 0.0;  // RMS over the four corners of |reprojected − detected|, px
};

// A marker in one frame. A planar square's pose is ambiguous from one view: the reprojection
// error has two local minima, the true pose and its mirror tilt about the viewing ray (IPPE,
// Collins & Bartoli 2014), nearly equal for a small, far or frontal marker, so that with pixel
// noise the lower-error one is the mirror in a good share of frames (a 5 cm marker at 0.9 m and
// 0.28 rad off-axis: one frame in ten, its orientation 0.55 rad off). `best` is the lower-error
// solution; `mirror` the other one where it is a plausible pose too (in front of the camera and
// within the detector's limits), empty where the view is unambiguous or the solver gives one.
struct MarkerSighting {
  int id = 0;
  MarkerPoseSolution best;
  std::optional<MarkerPoseSolution> mirror;
};

// The timeouts of a marker tracker's memory, s, and what it knows of its detector's noise.
struct MarkerMemoryConfig {
  double frame_timeout_s = 0.5;  // no frame for longer: the output is invalid (kNotResponding)
  double forget_after_s = 1.0;   // a marker not seen for longer drops out of the list
  // σ of a detected corner's pixel coordinates (the detector's calibration), px. 0: unknown, and
  // an ambiguous sighting reports its lower-error solution (no evidence is weighed).
  double corner_noise_px = 0.0;
  // Bound on the evidence (nats) a track keeps for its branch, so that a track that was wrong for
  // long (the marker turned, or was carried) changes branch within a few frames of contrary
  // evidence.
  double branch_evidence_cap = 20.0;
};

// What every marker tracker remembers between frames (hw/sim/ar_marker_tracker.h,
// hw/camera/aruco_tracker.h, hw/mavlink/marker_targets.h), so that they share one health
// semantics: each marker's last pose with the time it was seen, and the time of the last frame.
// Output(now_s) is healthy while the last frame is at most frame_timeout_s old and lists the
// markers seen at most forget_after_s ago with their ages (ascending id); Status(now_s) is
// kNotResponding with `no_frames_reason` (static text) past frame_timeout_s. A hidden marker only
// ages. Times are seconds on the caller's clock.
//
// An ambiguous sighting (MarkerSighting::mirror) is resolved over frames, not by one frame's
// lower error. A marker seen within forget_after_s is a track with a branch: of a sighting's two
// solutions, the one whose orientation is nearer the branch's last is the branch's (the camera
// turns little in a frame; the two solutions lie about 2× the marker's tilt off the viewing ray
// apart). With Gaussian corner noise of σ = corner_noise_px the log-likelihood ratio of the two
// is ℓ = (SSE_other − SSE_branch) / (2σ²) = 2 (rms_other² − rms_branch²) / σ² (SSE the sum of
// the four corners' squared residuals, 4 rms²). The track sums ℓ over its frames (its evidence,
// at most branch_evidence_cap); when the sum falls below zero the other branch is the likelier
// and the track changes to it (its evidence then −sum).
//  - A new track starts from its first frame's evidence, so from the lower-error solution.
//  - A sighting with one plausible solution is reported as it is and sets the branch, with the
//    evidence at the cap.
//  - A frame whose two solutions are about equally near the branch (the solver's two starts fell
//    into one minimum, or the branch lies between them: the nearer is not within
//    kClearAssociation of the farther's distance) tells nothing: its nearer solution is
//    reported, and the branch and its evidence are kept.
// The reported pose is the branch's solution of the latest frame; sightings reported by their
// higher-error solution are counted (mirror_reports()).
class MarkerMemory {
 public:
  MarkerMemory(MarkerMemoryConfig config, std::string_view no_frames_reason);

  // A frame arrived at `time_s` (with or without markers in it).
  void OnFrame(double time_s) { last_frame_s_ = time_s; }
  // Marker `id` was seen at `pose_in_camera` (optical frame) at `time_s`: an unambiguous pose.
  void Saw(int id, const Eigen::Isometry3d& pose_in_camera, double time_s);
  // A sighting whose pose may be ambiguous (the class comment).
  void Saw(const MarkerSighting& sighting, double time_s);

  TrackerOutput Output(double now_s) const;
  DriverStatus Status(double now_s) const;

  // Ambiguous sightings reported by their higher-error solution, the track's branch.
  std::uint64_t mirror_reports() const { return mirror_reports_; }

 private:
  // A solution belongs to a track's branch when it is nearer the branch's last orientation than
  // this fraction of the other solution's distance.
  static constexpr double kClearAssociation = 0.5;

  struct Seen {
    Eigen::Isometry3d pose_in_camera;  // reported
    double time_s;
    double evidence;           // nats for the track's branch
    Eigen::Isometry3d branch;  // the branch's solution in the last frame that told it apart
  };
  MarkerMemoryConfig config_;
  std::string_view no_frames_reason_;
  std::map<int, Seen> last_seen_;
  double last_frame_s_ = -std::numeric_limits<double>::infinity();
  std::uint64_t mirror_reports_ = 0;
};

}  // namespace sortie::hw
