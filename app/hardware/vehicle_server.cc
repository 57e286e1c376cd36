#include "app/hardware/vehicle_server.h"

#include <sstream>
#include <stdexcept>

#include "hw/mavlink/marker_targets.h"

namespace sortie::app {

VehicleServer::VehicleServer(world::WorldDescription world, std::uint64_t seed,
                             const std::string& endpoint, const hw::mavlink::Clock& clock,
                             hw::mavlink::VehicleEndpointConfig config,
                             hw::sim::SimHardwareConfig hardware_config,
                             const hw::sim::FaultScenario& faults, VehicleBehaviour behaviour)
    : clock_(clock),
      hardware_(std::move(world), seed, std::move(hardware_config), faults),
      time_offset_s_(hardware_.time() - clock.Now()),
      behaviour_(behaviour) {
  std::string error;
  const auto address = hw::mavlink::ParseEndpoint(endpoint, &error);
  if (!address) throw std::runtime_error(error);
  auto transport = hw::mavlink::OpenTransport(*address, &error);
  if (!transport) throw std::runtime_error(error);
  config.start_ready = false;  // BOOT until the first Step has caught up with the clock
  endpoint_ = std::make_unique<hw::mavlink::VehicleEndpoint>(std::move(transport), clock,
                                                             hardware_.autopilot(), config);
  endpoint_->misbehaviour().refuse_arming = behaviour_.refuse_arming;
  endpoint_->misbehaviour().refuse_mode = behaviour_.refuse_mode;
  for (const hw::sim::MarkerInWorld& marker : hardware_.sim_tracker().MarkersInWorld()) {
    marker_sizes_[marker.id] = marker.size_m;
  }
}

void VehicleServer::SendCameraFrame() {
  hw::sim::SimTracker& tracker = hardware_.sim_tracker();
  const double frame_s = tracker.Status().last_update_s;
  if (!(frame_s > last_camera_frame_s_)) return;  // no new frame (or the camera is stopped)
  last_camera_frame_s_ = frame_s;
  if (endpoint_->misbehaviour().drop_link) return;  // a cut radio carries no frames either
  ++camera_frames_sent_;
  bool any = false;
  const Eigen::Isometry3d camera_in_body = tracker.CameraInBody();
  for (const hw::TrackedMarker& marker : tracker.Output().markers) {
    if (marker.age_s > 1e-9) continue;  // not seen in this frame: the receiver ages it
    const auto size = marker_sizes_.find(marker.id);
    const auto target = hw::mavlink::LandingTargetFromMarker(
        marker.id, marker.pose_in_camera, camera_in_body,
        size == marker_sizes_.end() ? 0.0 : size->second, frame_s);
    if (!target) continue;
    endpoint_->SendLandingTarget(*target);
    ++marker_sightings_sent_;
    any = true;
  }
  if (!any) endpoint_->SendLandingTarget(hw::mavlink::EmptyFrameLandingTarget(frame_s));
}

void VehicleServer::Step() {
  const double now = clock_.Now();
  double target = now + time_offset_s_;
  if (const double lag = target - hardware_.time(); lag > kMaxLagS) {
    time_offset_s_ -= lag - kMaxLagS;
    lag_skipped_s_ += lag - kMaxLagS;
    target -= lag - kMaxLagS;
  }
  const double step = hardware_.simulation().time_step();
  double next_poll = now + kPollPeriodS;
  while (hardware_.time() + 0.5 * step <= target) {
    hardware_.Step();
    if (bridge_) bridge_->Step();
    SendCameraFrame();
    if (clock_.Now() >= next_poll) {
      endpoint_->Poll();
      next_poll = clock_.Now() + kPollPeriodS;
    }
  }
  if (!endpoint_->ready()) endpoint_->SetReady();  // caught up: serve commands
  endpoint_->Poll();

  // The autopilot's health as its own monitors report it.
  const hw::DriverStatus status = hardware_.autopilot().Status();
  if (status.health != reported_health_) {
    reported_health_ = status.health;
    endpoint_->Announce(status.ok() ? hw::mavlink::kSeverityInfo : hw::mavlink::kSeverityCritical,
                        status.ok() ? std::string("Autopilot healthy again")
                                    : "Autopilot " + std::string(hw::ToString(status.health)) +
                                          ": " + std::string(status.reason));
  }

  if (!offboard_since_s_ && endpoint_->mode() == hw::mavlink::VehicleMode::kOffboard) {
    offboard_since_s_ = now;
  }
  if (!offboard_since_s_) return;
  const double since = now - *offboard_since_s_;
  if (!overridden_ && behaviour_.pilot_override_after_s >= 0.0 &&
      since >= behaviour_.pilot_override_after_s) {
    overridden_ = true;
    endpoint_->SimulatePilotModeChange();
  }
  if (behaviour_.drop_link_after_s >= 0.0 && since >= behaviour_.drop_link_after_s) {
    endpoint_->misbehaviour().drop_link = true;
  }
}

void VehicleServer::Serve(const std::atomic<bool>& stop) {
  while (!stop.load()) {
    Step();
    endpoint_->link().WaitReadable(0.002);
  }
}

std::string VehicleServer::ServeServoBus(const hw::dynamixel::ArmGripperConfig& config) {
  servo_bus_ = std::make_unique<hw::dynamixel::SimServoBus>();
  bridge_ = std::make_unique<hw::dynamixel::SimBusBridge>(*servo_bus_, hardware_.arm(),
                                                          &hardware_.gripper(), config);
  bridge_->AddServos();
  servo_bus_->Start();
  return servo_bus_->slave_path();
}

std::string VehicleServer::ServoBusSummary() const {
  if (!servo_bus_) return "";
  using hw::dynamixel::Instruction;
  std::ostringstream out;
  out << "PING " << servo_bus_->InstructionCount(Instruction::kPing) << ", READ "
      << servo_bus_->InstructionCount(Instruction::kRead) << ", WRITE "
      << servo_bus_->InstructionCount(Instruction::kWrite) << ", SYNC_READ "
      << servo_bus_->InstructionCount(Instruction::kSyncRead) << ", SYNC_WRITE "
      << servo_bus_->InstructionCount(Instruction::kSyncWrite);
  return out.str();
}

}  // namespace sortie::app
