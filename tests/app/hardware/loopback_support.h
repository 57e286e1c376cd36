// Loopback set-up shared by the hardware tests: a driver port the OS says is free, and the
// endpoint a vehicle sends to it on.
#pragma once

#include <cstdint>
#include <string>

#include "hw/mavlink/transport.h"

namespace sortie::app::testing {

// Binds `endpoint` (port 0: the OS chooses) once and releases it, so that a driver opened on the
// returned port next is where a vehicle started meanwhile sends. 0 with *error when it cannot be
// bound.
inline std::uint16_t FreeUdpPort(const hw::mavlink::EndpointAddress& endpoint, std::string* error) {
  const auto probe = hw::mavlink::OpenTransport(endpoint, error);
  return probe ? probe->LocalPort() : 0;
}

// The endpoint a vehicle on this machine sends to the driver's `port` on.
inline std::string VehicleEndpointTo(std::uint16_t port) {
  return "udpout://127.0.0.1:" + std::to_string(port);
}

}  // namespace sortie::app::testing
