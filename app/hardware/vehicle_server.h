// `sortie vehicle`: sortie's simulation of a world served as a PX4-like MAVLink vehicle. The
// SimHardware's autopilot is behind a hw::mavlink::VehicleEndpoint; the server advances the
// simulation to the clock's time and polls the endpoint.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "hw/mavlink/clock.h"
#include "hw/mavlink/vehicle_endpoint.h"
#include "hw/sim/sim_hardware.h"
#include "world/world_file.h"

namespace sortie::app {

class VehicleServer {
 public:
  // Throws std::runtime_error with the endpoint's reason when it cannot be opened.
  VehicleServer(world::WorldDescription world, std::uint64_t seed, const std::string& endpoint,
                const hw::mavlink::Clock& clock, hw::mavlink::VehicleEndpointConfig config = {},
                hw::sim::SimHardwareConfig hardware_config = {});

  // Advances the simulation to the clock's time (whole world steps) and polls the endpoint.
  void Step();
  // Steps until `stop` is set, waiting on the socket between steps (≤ 2 ms): on a wall clock this
  // runs the simulation in real time.
  void Serve(const std::atomic<bool>& stop);

  hw::mavlink::VehicleEndpoint& endpoint() { return *endpoint_; }
  hw::sim::SimHardware& hardware() { return hardware_; }

 private:
  const hw::mavlink::Clock& clock_;
  hw::sim::SimHardware hardware_;
  double time_offset_s_;  // simulation time at clock zero
  std::unique_ptr<hw::mavlink::VehicleEndpoint> endpoint_;
};

}  // namespace sortie::app
