#include "hw/sim/sim_hardware.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <set>

namespace sortie::hw::sim {
namespace {

std::set<int> WorldMarkerIds(const world::WorldDescription& world) {
  std::set<int> ids;
  for (const world::Package& package : world.packages) ids.insert(package.marker_id);
  for (const world::Slot& slot : world.slots) {
    if (slot.marker) ids.insert(slot.marker->id);
  }
  for (const world::Marker& marker : world.markers) ids.insert(marker.id);
  return ids;
}

[[noreturn]] void Refuse(const FaultScenario& scenario, const FaultSpec& spec,
                         const std::string& subkey, const std::string& message) {
  throw FaultScenarioError(scenario.file.empty() ? "<scenario>" : scenario.file, spec.line,
                           subkey.empty() ? spec.key : spec.key + "." + subkey, message);
}

class Hasher {
 public:
  void Add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= 0x100000001B3ULL;
    }
  }
  void Add(double value) { Add(&value, sizeof value); }
  void Add(std::uint64_t value) { Add(&value, sizeof value); }
  void Add(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) Add(v[i]);
  }
  void Add(const Eigen::Isometry3d& pose) {
    for (int i = 0; i < 16; ++i) Add(pose.matrix().data()[i]);
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xCBF29CE484222325ULL;
};

Eigen::Vector3d HorizontalDirection(RandomStream& random) {
  const double angle = random.Uniform(0.0, 2.0 * std::numbers::pi);
  return Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
}

}  // namespace

void CheckFaultsProducible(const FaultScenario& scenario, const world::WorldDescription& world) {
  const std::set<int> marker_ids = WorldMarkerIds(world);
  for (const FaultSpec& spec : scenario.faults) {
    const FaultParameters& p = spec.parameters;
    const std::string name(FaultName(spec.kind));
    switch (spec.kind) {
      case FaultKind::kObjectMisplacedOnShelf:
      case FaultKind::kGripperFailsToHold:
      case FaultKind::kMocapLostWhileGripping:
      case FaultKind::kObjectOutOfWorkspace:
        if (world.packages.empty()) {
          Refuse(scenario, spec, "",
                 "the simulator cannot produce fault '" + name + "' in world '" + world.name +
                     "': it has no packages");
        }
        if (spec.kind == FaultKind::kObjectOutOfWorkspace && !p.object.empty() &&
            std::none_of(world.packages.begin(), world.packages.end(),
                         [&](const world::Package& package) { return package.name == p.object; })) {
          Refuse(scenario, spec, "object",
                 "world '" + world.name + "' has no package named '" + p.object + "'");
        }
        break;
      case FaultKind::kMarkerOcclusion:
        if (p.marker_id >= 0 && !marker_ids.contains(p.marker_id)) {
          Refuse(scenario, spec, "marker_id",
                 "world '" + world.name + "' has no marker " + std::to_string(p.marker_id));
        }
        break;
      case FaultKind::kTrackerIdConfusion:
        if (p.swap) {
          for (const int id : {p.swap->first, p.swap->second}) {
            if (!marker_ids.contains(id)) {
              Refuse(scenario, spec, "swap",
                     "world '" + world.name + "' has no marker " + std::to_string(id));
            }
          }
        } else if (marker_ids.empty()) {
          Refuse(scenario, spec, "",
                 "the simulator cannot produce fault '" + name + "': the world has no markers");
        }
        break;
      default:
        break;
    }
  }
}

namespace {

world::WorldDescription Checked(world::WorldDescription world, const FaultScenario& faults) {
  CheckFaultsProducible(faults, world);
  return world;
}

}  // namespace

SimHardware::SimHardware(world::WorldDescription world, std::uint64_t trial_seed,
                         SimHardwareConfig config, const FaultScenario& faults)
    : world_(Checked(std::move(world), faults)),
      trial_seed_(trial_seed),
      injector_(FaultSchedule::Draw(faults, trial_seed)) {
  const JointVector joints = config.initial_joints.value_or(config.arm.folded);
  simulation_ =
      std::make_unique<world::Simulation>(world_, config.simulation, joints.x(), joints.y());
  autopilot_ = std::make_unique<SimAutopilot>(*simulation_, config.autopilot, trial_seed);
  arm_ = std::make_unique<SimArm>(*simulation_, config.arm);
  gripper_ = std::make_unique<SimGripper>(*simulation_);
  motion_capture_ =
      std::make_unique<SimMotionCapture>(*simulation_, config.motion_capture, trial_seed);
  tracker_ = std::make_unique<SimTracker>(*simulation_, config.tracker, trial_seed);
}

void SimHardware::Advance(double seconds) {
  const auto steps = static_cast<std::int64_t>(std::llround(seconds / simulation_->time_step()));
  for (std::int64_t i = 0; i < steps; ++i) Step();
}

void SimHardware::Step() {
  const double now = simulation_->time();
  const double dt = simulation_->time_step();
  ApplyFaultEdges(now);
  ApplyFaultLevels(dt);

  const std::optional<int> attached_before = simulation_->Gripper().attached_package;
  autopilot_->BeforeStep();
  arm_->BeforeStep();
  gripper_->BeforeStep();
  simulation_->Step();

  const double after = simulation_->time();
  autopilot_->AfterStep();
  arm_->AfterStep();
  gripper_->AfterStep();
  motion_capture_->AfterStep();
  tracker_->AfterStep();

  const std::optional<int> attached_after = simulation_->Gripper().attached_package;
  if (attached_after && !attached_before) injector_.NotifyGripperAttached(after);
  // Only a commanded release places a package (a failed hold is a drop, not a placement).
  if (attached_before && !attached_after && !gripper_->State().engaged) {
    last_released_package_ = attached_before;
    injector_.NotifyGripperReleased(after);
  }
}

void SimHardware::ApplyFaultEdges(double now) {
  for (const FaultEdge& edge : injector_.Advance(now)) {
    const ScheduledFault& fault = injector_.Faults()[edge.index];
    const FaultParameters& p = fault.spec.parameters;
    if (!edge.started) {
      if (edge.kind == FaultKind::kWindGusts) {
        wind_.reset();
        simulation_->SetExternalForce(Eigen::Vector3d::Zero());
      }
      injector_.Record(now, edge, "ended");
      continue;
    }
    switch (edge.kind) {
      case FaultKind::kObjectMisplacedOnShelf:
        MisplaceReleasedPackage(edge);
        break;
      case FaultKind::kGripperFailsToHold:
        if (const std::optional<int> held = simulation_->Gripper().attached_package) {
          gripper_->FailHold();
          injector_.Record(now, edge, "magnets let go of package " + world_.packages[*held].name);
        } else {
          injector_.Rearm(edge.index);  // nothing held any more: wait for the next grasp
        }
        break;
      case FaultKind::kMocapLostWhileGripping:
        injector_.Record(now, edge, "motion capture delivers no samples");
        break;
      case FaultKind::kControllerFailure:
        injector_.Record(now, edge,
                         p.controller_mode == ControllerFailureMode::kCorruptCommands
                             ? "controller critical, roll/pitch commands biased"
                             : "controller critical");
        break;
      case FaultKind::kGripperSwitchFailsToDetect:
        injector_.Record(now, edge,
                         p.switch_mode == SwitchFailureMode::kStuckOpen
                             ? "contact switch stuck open"
                             : "contact switch stuck closed");
        break;
      case FaultKind::kObjectOutOfWorkspace:
        MovePackageOutOfWorkspace(edge);
        break;
      case FaultKind::kCameraStops:
        injector_.Record(now, edge, "camera delivers no frames");
        break;
      case FaultKind::kWindGusts: {
        WindGustConfig wind{p.mean_velocity_mps, p.gust_std_mps, p.correlation_time_s,
                            p.drag_n_per_mps};
        wind_.emplace(wind, fault.effect_seed);
        injector_.Record(now, edge, "wind gusts start");
        break;
      }
      case FaultKind::kBatterySag:
        autopilot_->battery().Sag(p.drop_percent);
        injector_.Record(
            now, edge,
            "battery dropped to " + std::to_string(autopilot_->battery().percent()) + " %");
        break;
      case FaultKind::kMarkerOcclusion:
        injector_.Record(now, edge,
                         p.marker_id < 0 ? "every marker hidden"
                                         : "marker " + std::to_string(p.marker_id) + " hidden");
        break;
      case FaultKind::kTrackerIdConfusion:
        injector_.Record(now, edge, "tracker confuses marker ids");
        break;
    }
  }
}

void SimHardware::ApplyFaultLevels(double dt) {
  motion_capture_->set_blocked(injector_.IsActive(FaultKind::kMocapLostWhileGripping));
  tracker_->set_camera_stopped(injector_.IsActive(FaultKind::kCameraStops));

  if (const ScheduledFault* fault = injector_.Active(FaultKind::kControllerFailure)) {
    if (!controller_fault_) {
      controller_fault_ =
          ControllerFaultInfo{fault->spec.parameters.controller_mode, time(), fault->spec.key};
    }
    const bool corrupt =
        fault->spec.parameters.controller_mode == ControllerFailureMode::kCorruptCommands;
    const double bias = corrupt ? fault->spec.parameters.bias_rad : 0.0;
    autopilot_->set_command_bias(Eigen::Vector2d(bias, bias));
  } else {
    controller_fault_.reset();
    autopilot_->set_command_bias(Eigen::Vector2d::Zero());
  }

  if (const ScheduledFault* fault = injector_.Active(FaultKind::kGripperSwitchFailsToDetect)) {
    gripper_->set_stuck_switch(fault->spec.parameters.switch_mode ==
                               SwitchFailureMode::kStuckClosed);
  } else {
    gripper_->set_stuck_switch(std::nullopt);
  }

  if (const ScheduledFault* fault = injector_.Active(FaultKind::kMarkerOcclusion)) {
    tracker_->set_occluded_marker(fault->spec.parameters.marker_id);
  } else {
    tracker_->set_occluded_marker(-2);
  }

  if (const ScheduledFault* fault = injector_.Active(FaultKind::kTrackerIdConfusion)) {
    if (!confusion_active_) {
      const std::optional<std::pair<int, int>> swap = fault->spec.parameters.swap;
      tracker_->set_id_confusion(
          [swap](int id) {
            if (!swap) return id + 1;
            if (id == swap->first) return swap->second;
            if (id == swap->second) return swap->first;
            return id;
          },
          fault->spec.parameters.probability_per_frame, fault->effect_seed);
      confusion_active_ = true;
    }
  } else if (confusion_active_) {
    tracker_->clear_id_confusion();
    confusion_active_ = false;
  }

  if (const ScheduledFault* fault = injector_.Active(FaultKind::kBatterySag)) {
    autopilot_->battery().Sag(fault->spec.parameters.extra_drain_percent_per_s * dt);
  }

  if (wind_) {
    wind_->Step(dt);
    simulation_->SetExternalForce(wind_->Force());
  }
}

void SimHardware::MisplaceReleasedPackage(const FaultEdge& edge) {
  if (!last_released_package_) return;
  const ScheduledFault& fault = injector_.Faults()[edge.index];
  RandomStream random(fault.effect_seed, "misplace");
  const int index = *last_released_package_;
  Eigen::Isometry3d pose = simulation_->PackageState(index).pose;
  pose.translation() += fault.spec.parameters.offset_m * HorizontalDirection(random);
  simulation_->SetPackagePose(index, pose);
  injector_.Record(time(), edge,
                   "package " + world_.packages[index].name + " pushed " +
                       std::to_string(fault.spec.parameters.offset_m) + " m off its place");
}

void SimHardware::MovePackageOutOfWorkspace(const FaultEdge& edge) {
  const ScheduledFault& fault = injector_.Faults()[edge.index];
  const FaultParameters& p = fault.spec.parameters;
  RandomStream random(fault.effect_seed, "out_of_workspace");
  const std::optional<int> held = simulation_->Gripper().attached_package;
  std::vector<int> candidates;
  for (int i = 0; i < static_cast<int>(world_.packages.size()); ++i) {
    if (held && *held == i) continue;
    if (!p.object.empty() && world_.packages[i].name != p.object) continue;
    candidates.push_back(i);
  }
  // Always draw, so the direction does not depend on how many candidates there are.
  const double choice = random.Uniform();
  const Eigen::Vector3d direction = HorizontalDirection(random);
  if (candidates.empty()) {
    injector_.Record(time(), edge, "no package free to move");
    return;
  }
  const int index = candidates[std::min(
      candidates.size() - 1,
      static_cast<std::size_t>(choice * static_cast<double>(candidates.size())))];
  const world::Package& package = world_.packages[index];
  Eigen::Isometry3d pose = simulation_->PackageState(index).pose;
  Eigen::Vector3d position = pose.translation() + p.distance_m * direction;
  const double margin = package.size.maxCoeff();
  for (int axis = 0; axis < 2; ++axis) {
    position[axis] =
        std::clamp(position[axis], world_.room.min[axis] + margin, world_.room.max[axis] - margin);
  }
  position.z() = world_.room.min.z() + 0.5 * package.size.z() + 0.005;  // on the floor
  pose.translation() = position;
  simulation_->SetPackagePose(index, pose);
  injector_.Record(time(), edge,
                   "package " + package.name + " moved out of the workspace to (" +
                       std::to_string(position.x()) + ", " + std::to_string(position.y()) + ")");
}

std::optional<ControllerFaultInfo> SimHardware::ControllerFault() const {
  return controller_fault_;
}

Eigen::Vector3d SimHardware::WindForce() const {
  return wind_ ? wind_->Force() : Eigen::Vector3d::Zero();
}

std::uint64_t SimHardware::StateHash() const {
  Hasher hasher;
  hasher.Add(simulation_->StateHash());
  const AutopilotState autopilot = autopilot_->State();
  hasher.Add(autopilot.vehicle.position);
  hasher.Add(autopilot.vehicle.angular_velocity);
  hasher.Add(autopilot.body_acceleration);
  hasher.Add(autopilot.battery_percent);
  hasher.Add(static_cast<std::uint64_t>(autopilot.mode));
  if (const std::optional<PoseMeasurement> sample = motion_capture_->Latest()) {
    hasher.Add(sample->sequence);
    hasher.Add(sample->pose);
    hasher.Add(sample->velocity);
  }
  const TrackerOutput output = tracker_->Output();
  hasher.Add(tracker_->frame_count());
  for (const TrackedMarker& marker : output.markers) {
    hasher.Add(static_cast<std::uint64_t>(marker.id));
    hasher.Add(marker.pose_in_camera);
  }
  hasher.Add(WindForce());
  hasher.Add(static_cast<std::uint64_t>(injector_.Log().size()));
  return hasher.value();
}

}  // namespace sortie::hw::sim
