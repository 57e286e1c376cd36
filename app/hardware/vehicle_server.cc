#include "app/hardware/vehicle_server.h"

#include <sstream>
#include <stdexcept>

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
  endpoint_ = std::make_unique<hw::mavlink::VehicleEndpoint>(std::move(transport), clock,
                                                             hardware_.autopilot(), config);
  endpoint_->misbehaviour().refuse_arming = behaviour_.refuse_arming;
  endpoint_->misbehaviour().refuse_mode = behaviour_.refuse_mode;
}

void VehicleServer::Step() {
  const double now = clock_.Now();
  const double target = now + time_offset_s_;
  const double step = hardware_.simulation().time_step();
  while (hardware_.time() + 0.5 * step <= target) {
    hardware_.Step();
    if (bridge_) bridge_->Step();
  }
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
