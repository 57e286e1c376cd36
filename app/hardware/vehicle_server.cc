#include "app/hardware/vehicle_server.h"

#include <stdexcept>

namespace sortie::app {

VehicleServer::VehicleServer(world::WorldDescription world, std::uint64_t seed,
                             const std::string& endpoint, const hw::mavlink::Clock& clock,
                             hw::mavlink::VehicleEndpointConfig config,
                             hw::sim::SimHardwareConfig hardware_config)
    : clock_(clock),
      hardware_(std::move(world), seed, std::move(hardware_config)),
      time_offset_s_(hardware_.time() - clock.Now()) {
  std::string error;
  const auto address = hw::mavlink::ParseEndpoint(endpoint, &error);
  if (!address) throw std::runtime_error(error);
  auto transport = hw::mavlink::OpenTransport(*address, &error);
  if (!transport) throw std::runtime_error(error);
  endpoint_ = std::make_unique<hw::mavlink::VehicleEndpoint>(std::move(transport), clock,
                                                             hardware_.autopilot(), config);
}

void VehicleServer::Step() {
  const double target = clock_.Now() + time_offset_s_;
  const double step = hardware_.simulation().time_step();
  while (hardware_.time() + 0.5 * step <= target) hardware_.Step();
  endpoint_->Poll();
}

void VehicleServer::Serve(const std::atomic<bool>& stop) {
  while (!stop.load()) {
    Step();
    endpoint_->link().WaitReadable(0.002);
  }
}

}  // namespace sortie::app
