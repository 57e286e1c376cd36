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

// The knock's direction: the scenario's, or a seeded one (drawn either way, so that the stream
// stays the same).
Eigen::Vector3d HorizontalDirection(RandomStream& random,
                                    const std::optional<Eigen::Vector2d>& given) {
  const double angle = random.Uniform(0.0, 2.0 * std::numbers::pi);
  if (given) return Eigen::Vector3d(given->x(), given->y(), 0.0);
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

// plant.package_placement: each package's initial pose jittered from its own stream.
world::WorldDescription Placed(world::WorldDescription world, std::uint64_t trial_seed) {
  const world::PackagePlacementConfig& placement = world.plant.package_placement;
  if (!placement.enabled) return world;
  for (world::Package& package : world.packages) {
    RandomStream random(trial_seed, "plant/package_placement/" + package.name);
    const double dx =
        random.Uniform(-placement.position_jitter_m.x(), placement.position_jitter_m.x());
    const double dy =
        random.Uniform(-placement.position_jitter_m.y(), placement.position_jitter_m.y());
    const double yaw = random.Uniform(-placement.yaw_jitter_rad, placement.yaw_jitter_rad);
    package.pose.translation() += Eigen::Vector3d(dx, dy, 0.0);
    package.pose.linear() =
        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * package.pose.linear();
  }
  return world;
}

// The drivers' share of the plant (world/plant.h).
SimHardwareConfig WithPlant(SimHardwareConfig config, const world::WorldDescription& world,
                            std::uint64_t trial_seed) {
  const world::PlantDescription& plant = world.plant;
  if (plant.motion_capture.enabled) {
    config.motion_capture.latency_s = plant.motion_capture.latency_s;
    config.motion_capture.jitter_s = plant.motion_capture.jitter_s;
    config.motion_capture.dropout_start_probability =
        plant.motion_capture.dropout_start_probability;
  }
  if (plant.attitude_bias.enabled) {
    RandomStream random(trial_seed, "plant/attitude_bias");
    config.autopilot.attitude_bias_rad.x() = random.Normal(0.0, plant.attitude_bias.sigma_rad);
    config.autopilot.attitude_bias_rad.y() = random.Normal(0.0, plant.attitude_bias.sigma_rad);
  }
  if (plant.motor_lag.enabled) {
    config.autopilot.motor_time_constant_s = plant.motor_lag.time_constant_s;
  }
  if (plant.battery_sag.enabled) {
    LoadSagConfig& sag = config.autopilot.thrust.load_sag;
    sag.enabled = true;
    sag.internal_resistance_ohm = plant.battery_sag.internal_resistance_ohm;
    sag.nominal_voltage_v = plant.battery_sag.nominal_voltage_v;
    sag.hover_current_a = plant.battery_sag.hover_current_a;
    sag.hover_force_n = world.robot.TotalMass() * world.gravity;
  }
  if (plant.camera.enabled) {
    CameraConfig::Pinhole& pinhole = config.tracker.camera.pinhole;
    pinhole.enabled = true;
    pinhole.width_px = plant.camera.width_px;
    pinhole.height_px = plant.camera.height_px;
    pinhole.pixel_noise_px = plant.camera.pixel_noise_px;
    pinhole.min_perimeter_rate = plant.camera.min_perimeter_rate;
    config.tracker.latency_s = plant.camera.latency_s;
    // The tracker's calibration knows its detector's corner noise: it weighs the two poses of an
    // ambiguous view by it (hw/tracker.h, MarkerMemory).
    config.tracker.tracker.corner_noise_px = plant.camera.pixel_noise_px;
  }
  return config;
}

}  // namespace

SimHardware::SimHardware(world::WorldDescription world, std::uint64_t trial_seed,
                         SimHardwareConfig config, const FaultScenario& faults)
    : world_(Placed(Checked(std::move(world), faults), trial_seed)),
      trial_seed_(trial_seed),
      injector_(FaultSchedule::Draw(faults, trial_seed)) {
  config = WithPlant(std::move(config), world_, trial_seed);
  if (world_.plant.turbulence.enabled) turbulence_.emplace(world_.plant.turbulence, trial_seed);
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
  if (turbulence_) {
    const world::BodyState body = simulation_->QuadrotorState();
    const double airspeed = (body.linear_velocity - turbulence_->velocity()).norm();
    simulation_->SetWindVelocity(turbulence_->Step(dt, airspeed));
  }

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
  CheckFaultEffects();
}

void SimHardware::CheckFaultEffects() {
  const double now = simulation_->time();
  auto mark = [&](FaultKind kind, const std::string& effect) {
    if (const ScheduledFault* fault = injector_.Active(kind)) {
      injector_.MarkEffect(fault->index, now, effect);
    }
  };
  const std::uint64_t mocap = motion_capture_->model().faulted_count();
  if (mocap > mocap_faulted_)
    mark(FaultKind::kMocapLostWhileGripping, "motion-capture samples changed");
  mocap_faulted_ = mocap;
  if (tracker_->suppressed_frames() > camera_suppressed_)
    mark(FaultKind::kCameraStops, "a frame was not taken");
  camera_suppressed_ = tracker_->suppressed_frames();
  if (tracker_->hidden_detections() > hidden_)
    mark(FaultKind::kMarkerOcclusion, "a marker in view was hidden");
  hidden_ = tracker_->hidden_detections();
  if (tracker_->confused_detections() > confused_)
    mark(FaultKind::kTrackerIdConfusion, "a detection got another id");
  confused_ = tracker_->confused_detections();
  if (injector_.IsActive(FaultKind::kGripperSwitchFailsToDetect) &&
      gripper_->State().contact != simulation_->Gripper().switch_pressed) {
    mark(FaultKind::kGripperSwitchFailsToDetect, "switch reading differs from the plate's contact");
  }
  // The force this step flew with, not the configured drag: no mean and no gust push nothing.
  if (wind_ && wind_->Force().norm() > 0.0) mark(FaultKind::kWindGusts, "gust force on the body");
  if (injector_.IsActive(FaultKind::kControllerFailure)) {
    const ScheduledFault* fault = injector_.Active(FaultKind::kControllerFailure);
    const bool corrupt =
        fault->spec.parameters.controller_mode == ControllerFailureMode::kCorruptCommands;
    if (corrupt ? autopilot_->mode() == FlightMode::kRpyt : autopilot_->propulsion_fault_acted()) {
      mark(FaultKind::kControllerFailure,
           corrupt ? "biased roll/pitch commands flown" : "rotors delivered less than asked");
    }
  }
  if (weak_magnet_fault_) {
    if (simulation_->Magnet().pulled_off) {
      injector_.MarkEffect(*weak_magnet_fault_, now, "the package came off the weakened magnet");
    }
    if (!gripper_->State().engaged) {  // released: the magnet wheel is reset
      simulation_->SetMagnetHoldingForce(std::nullopt);
      weak_magnet_fault_.reset();
    }
  }
  for (auto it = watches_.begin(); it != watches_.end();) {
    if (now < it->check_at_s) {
      ++it;
      continue;
    }
    const double moved =
        (simulation_->PackageState(it->package).pose.translation() - it->start).norm();
    if (moved > 0.02) {
      injector_.MarkEffect(it->fault_index, now,
                           "package " + world_.packages[it->package].name + " moved " +
                               std::to_string(moved) + " m");
    }
    it = watches_.erase(it);
  }
}

void SimHardware::WatchDisplacement(std::size_t fault_index, int package) {
  watches_.push_back({fault_index, package, simulation_->PackageState(package).pose.translation(),
                      simulation_->time() + 2.0});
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
        KickReleasedPackage(edge);
        break;
      case FaultKind::kGripperFailsToHold:
        if (const std::optional<int> held = simulation_->Gripper().attached_package) {
          simulation_->SetMagnetHoldingForce(p.holding_force_n);
          weak_magnet_fault_ = edge.index;
          injector_.Record(now, edge,
                           "magnet holding force drops to " + std::to_string(p.holding_force_n) +
                               " N holding package " + world_.packages[*held].name);
        } else {
          injector_.Rearm(edge.index);  // nothing held any more: wait for the next grasp
        }
        break;
      case FaultKind::kMocapLostWhileGripping:
        injector_.Record(
            now, edge,
            p.mocap_mode == MocapFailureMode::kDropout ? "motion capture withholds samples"
            : p.mocap_mode == MocapFailureMode::kFreeze
                ? "motion capture freezes on its last pose"
                : "motion capture lags by " + std::to_string(p.extra_latency_s) + " s");
        break;
      case FaultKind::kControllerFailure:
        injector_.Record(
            now, edge,
            p.controller_mode == ControllerFailureMode::kCorruptCommands
                ? "roll/pitch commands biased by " + std::to_string(p.bias_rad) + " rad"
            : p.controller_mode == ControllerFailureMode::kActuatorSaturation
                ? "rotor thrust limited to " + std::to_string(p.max_thrust_command) + " of 100"
                : "rotor " +
                      std::to_string(p.motor < 0 ? static_cast<int>(fault.effect_seed % 4)
                                                 : p.motor) +
                      " at " + std::to_string(p.efficiency) + " of its thrust");
        break;
      case FaultKind::kGripperSwitchFailsToDetect:
        injector_.Record(now, edge,
                         p.switch_mode == SwitchFailureMode::kStuckOpen
                             ? "contact switch stuck open"
                             : "contact switch stuck closed");
        break;
      case FaultKind::kObjectOutOfWorkspace:
        KnockPackage(edge);
        break;
      case FaultKind::kCameraStops:
        injector_.Record(now, edge, "camera delivers no frames");
        break;
      case FaultKind::kWindGusts: {
        WindGustConfig wind{p.mean_velocity_mps, p.gust_std_mps, p.correlation_time_s,
                            p.drag_n_per_mps};
        wind_.emplace(wind, fault.effect_seed);
        injector_.Record(now, edge, "wind gusts start");  // takes effect once it pushes
        break;
      }
      case FaultKind::kBatterySag: {
        const double before = autopilot_->battery().percent();
        autopilot_->battery().Sag(p.drop_percent);
        injector_.Record(
            now, edge,
            "battery dropped to " + std::to_string(autopilot_->battery().percent()) + " %");
        if (autopilot_->battery().percent() < before) {
          injector_.MarkEffect(edge.index, now, "charge and thrust gain fell");
        }
        break;
      }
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
  if (const ScheduledFault* fault = injector_.Active(FaultKind::kMocapLostWhileGripping)) {
    const FaultParameters& p = fault->spec.parameters;
    motion_capture_->set_fault(
        p.mocap_mode == MocapFailureMode::kDropout  ? MotionCaptureFault::kDropout
        : p.mocap_mode == MocapFailureMode::kFreeze ? MotionCaptureFault::kFreeze
                                                    : MotionCaptureFault::kLag,
        p.extra_latency_s);
  } else {
    motion_capture_->set_fault(MotionCaptureFault::kNone);
  }
  tracker_->set_camera_stopped(injector_.IsActive(FaultKind::kCameraStops));

  autopilot_->set_command_bias(Eigen::Vector2d::Zero());
  autopilot_->set_propulsion_fault(std::nullopt);
  if (const ScheduledFault* fault = injector_.Active(FaultKind::kControllerFailure)) {
    const FaultParameters& p = fault->spec.parameters;
    if (p.controller_mode == ControllerFailureMode::kCorruptCommands) {
      autopilot_->set_command_bias(Eigen::Vector2d(p.bias_rad, p.bias_rad));
    } else {
      PropulsionFault propulsion;
      if (p.controller_mode == ControllerFailureMode::kMotorDegraded) {
        const int motor = p.motor < 0 ? static_cast<int>(fault->effect_seed % 4) : p.motor;
        propulsion.efficiency[motor] = p.efficiency;
      } else {
        propulsion.max_command = p.max_thrust_command;
      }
      autopilot_->set_propulsion_fault(propulsion);
    }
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

namespace {

// The impulse of a knock: given, or the one that would slide the package `distance` on a flat
// surface of its own friction μ: m v with v²/(2 μ g) = distance.
double KnockImpulse(const FaultParameters& p, double distance, const world::Package& package,
                    double gravity) {
  if (p.impulse_n_s) return *p.impulse_n_s;
  return package.mass * std::sqrt(2.0 * package.friction * gravity * distance);
}

}  // namespace

void SimHardware::KickReleasedPackage(const FaultEdge& edge) {
  const ScheduledFault& fault = injector_.Faults()[edge.index];
  RandomStream random(fault.effect_seed, "misplace");
  const Eigen::Vector3d direction = HorizontalDirection(random, fault.spec.parameters.direction);
  if (!last_released_package_) {
    injector_.Record(time(), edge, "no package released");
    return;
  }
  const int index = *last_released_package_;
  const world::Package& package = world_.packages[index];
  const double impulse =
      KnockImpulse(fault.spec.parameters, fault.spec.parameters.offset_m, package, world_.gravity);
  WatchDisplacement(edge.index, index);
  simulation_->ApplyPackageImpulse(index, impulse * direction);
  injector_.Record(time(), edge,
                   "released package " + package.name + " repelled with " +
                       std::to_string(impulse) + " N s sideways");
}

void SimHardware::KnockPackage(const FaultEdge& edge) {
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
  const Eigen::Vector3d direction = HorizontalDirection(random, p.direction);
  if (candidates.empty()) {
    injector_.Record(time(), edge, "no package free to knock");
    return;
  }
  const int index = candidates[std::min(
      candidates.size() - 1,
      static_cast<std::size_t>(choice * static_cast<double>(candidates.size())))];
  const world::Package& package = world_.packages[index];
  const double impulse = KnockImpulse(p, p.distance_m, package, world_.gravity);
  WatchDisplacement(edge.index, index);
  simulation_->ApplyPackageImpulse(index, impulse * direction);
  injector_.Record(time(), edge,
                   "package " + package.name + " knocked with " + std::to_string(impulse) +
                       " N s towards (" + std::to_string(direction.x()) + ", " +
                       std::to_string(direction.y()) + ")");
}

Eigen::Vector3d SimHardware::TurbulenceVelocity() const {
  return turbulence_ ? turbulence_->velocity() : Eigen::Vector3d::Zero();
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
