#include "hw/sim/sim_tracker.h"

#include "world/simulation.h"

namespace sortie::hw::sim {
namespace {

CameraConfig WithRobotCamera(CameraConfig camera, const world::RobotDescription& robot) {
  if (camera.horizontal_fov_rad <= 0.0) camera.horizontal_fov_rad = robot.camera_horizontal_fov;
  if (camera.vertical_fov_rad <= 0.0) camera.vertical_fov_rad = robot.camera_vertical_fov;
  if (camera.max_range_m <= 0.0) camera.max_range_m = robot.camera_range;
  return camera;
}

}  // namespace

SimTracker::SimTracker(const world::Simulation& simulation, SimTrackerConfig config,
                       std::uint64_t trial_seed)
    : simulation_(simulation),
      camera_(WithRobotCamera(config.camera, simulation.world().robot), trial_seed),
      tracker_(config.tracker),
      latency_s_(config.latency_s) {}

TrackerOutput SimTracker::Output() const { return tracker_.Output(simulation_.time()); }

DriverStatus SimTracker::Status() const { return tracker_.Status(simulation_.time()); }

Eigen::Isometry3d SimTracker::CameraInBody() const {
  return simulation_.world().robot.camera_in_body;
}

void SimTracker::set_id_confusion(std::function<int(int)> confusion, double probability,
                                  std::uint64_t seed) {
  confusion_ = std::move(confusion);
  confusion_probability_ = probability;
  confusion_random_ = RandomStream(seed, "id_confusion");
}

std::vector<MarkerInWorld> SimTracker::MarkersInWorld() const {
  const world::WorldDescription& world = simulation_.world();
  std::vector<MarkerInWorld> markers;
  for (const world::Package& package : world.packages) {
    if (auto pose = simulation_.MarkerPose(package.marker_id)) {
      markers.push_back({package.marker_id, *pose, package.marker_size});
    }
  }
  for (const world::Slot& slot : world.slots) {
    if (slot.marker) markers.push_back({slot.marker->id, slot.marker->pose, slot.marker->size});
  }
  for (const world::Marker& marker : world.markers) {
    markers.push_back({marker.id, marker.pose, marker.size});
  }
  return markers;
}

bool SimTracker::LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  // The camera sits inside the quadrotor's collision box, which the ray ignores; a hit within
  // 1 cm of the marker is the marker's own surface. (This was a loop stepping past hits on the
  // body, dead since RayCast ignores the body: the outcome is the same, now decided analytically
  // where certain, world/ray_cast.h.)
  return simulation_.LineOfSight(from, to, 0.01);
}

void SimTracker::AfterStep() {
  const double now = simulation_.time();
  if (camera_.FrameDue(now)) {
    if (camera_stopped_) {
      ++suppressed_frames_;
    } else {
      ++frame_count_;
      const Eigen::Isometry3d camera_in_world =
          simulation_.QuadrotorState().pose * simulation_.world().robot.camera_in_body;
      std::vector<MarkerInWorld> markers = MarkersInWorld();
      if (occluded_marker_ != -2) {
        std::erase_if(markers, [&](const MarkerInWorld& m) {
          const bool hidden = occluded_marker_ == -1 || m.id == occluded_marker_;
          if (hidden && camera_.InView(camera_in_world, m)) ++hidden_detections_;
          return hidden;
        });
      }
      std::vector<MarkerDetection> detections = camera_.Observe(
          camera_in_world, markers,
          [this](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return LineOfSight(a, b); });
      if (confusion_) {
        for (MarkerDetection& detection : detections) {
          if (confusion_random_.Bernoulli(confusion_probability_)) {
            const int reported = confusion_(detection.id);
            if (reported != detection.id) ++confused_detections_;
            detection.id = reported;
          }
        }
      }
      in_flight_.push_back({now + latency_s_, std::move(detections)});
    }
  }
  while (!in_flight_.empty() && in_flight_.front().arrival_s <= now + 1e-9) {
    tracker_.OnFrame(now, in_flight_.front().detections);
    in_flight_.pop_front();
  }
}

}  // namespace sortie::hw::sim
