// The simulated onboard camera and AR-marker tracker: CameraModel frames at 30 Hz from the
// camera pose on the Bullet body, occlusion by ray casts into the simulation (the quadrotor's own
// body, which the camera sits in, is skipped), feeding ArMarkerTracker.
//
// Fault hooks: the camera stops (no frames: the tracker turns unhealthy), a marker is occluded
// (never detected), and ID confusion (detections of one ID reported as another).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <vector>

#include "hw/sim/ar_marker_tracker.h"
#include "hw/sim/camera_model.h"
#include "hw/sim/random_stream.h"
#include "hw/tracker.h"

namespace sortie::world {
class Simulation;
}

namespace sortie::hw::sim {

struct SimTrackerConfig {
  static CameraConfig DefaultCamera() {
    CameraConfig camera;
    camera.horizontal_fov_rad = camera.vertical_fov_rad = camera.max_range_m = 0.0;
    return camera;
  }
  // Field of view and range default to the world's RobotDescription camera when <= 0.
  CameraConfig camera = DefaultCamera();
  ArMarkerTrackerConfig tracker;
  // Capture to tracker output (exposure, transfer, detection), s; frames keep their order.
  double latency_s = 0.0;
};

class SimTracker final : public Tracker {
 public:
  SimTracker(const world::Simulation& simulation, SimTrackerConfig config,
             std::uint64_t trial_seed);

  TrackerOutput Output() const override;
  DriverStatus Status() const override;
  Eigen::Isometry3d CameraInBody() const override;

  void AfterStep();

  // Fault hooks.
  void set_camera_stopped(bool stopped) { camera_stopped_ = stopped; }
  // -2: none; -1: every marker; otherwise the marker id hidden.
  void set_occluded_marker(int marker_id) { occluded_marker_ = marker_id; }
  // Maps a detected id to a reported id while set (applied with `probability` per detection).
  void set_id_confusion(std::function<int(int)> confusion, double probability, std::uint64_t seed);
  void clear_id_confusion() { confusion_ = nullptr; }

  // Every marker in the world with its current pose (packages' markers follow them).
  std::vector<MarkerInWorld> MarkersInWorld() const;
  std::uint64_t frame_count() const { return frame_count_; }
  // What the fault hooks changed: frames not taken while stopped, in-view markers hidden,
  // detections given another id.
  std::uint64_t suppressed_frames() const { return suppressed_frames_; }
  std::uint64_t hidden_detections() const { return hidden_detections_; }
  std::uint64_t confused_detections() const { return confused_detections_; }

 private:
  bool LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;

  const world::Simulation& simulation_;
  CameraModel camera_;
  ArMarkerTracker tracker_;
  bool camera_stopped_ = false;
  int occluded_marker_ = -2;
  std::function<int(int)> confusion_;
  double confusion_probability_ = 1.0;
  RandomStream confusion_random_{0, "id_confusion"};
  std::uint64_t frame_count_ = 0;
  std::uint64_t suppressed_frames_ = 0;
  std::uint64_t hidden_detections_ = 0;
  std::uint64_t confused_detections_ = 0;
  double latency_s_ = 0.0;
  struct Frame {
    double arrival_s;
    std::vector<MarkerDetection> detections;
  };
  std::deque<Frame> in_flight_;
};

}  // namespace sortie::hw::sim
