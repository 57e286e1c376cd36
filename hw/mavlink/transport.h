// Byte transports for MAVLink over Boost.Asio: UDP (one datagram per frame) and serial ports.
//
// Endpoint strings (the `mavlink:` prefix is optional here; the hardware configuration uses it):
//   udp://HOST:PORT          bind HOST:PORT, send to whoever sent the latest datagram
//                            (PX4 SITL talks to an offboard computer on udp://0.0.0.0:14540)
//   udpout://HOST:PORT       bind an ephemeral local port, send to HOST:PORT (and accept replies)
//   serial:///dev/ttyX:BAUD  a serial device at BAUD (e.g. serial:///dev/ttyACM0:921600)
//
// Received bytes are queued up to a fixed bound (kMaxQueuedBytes); beyond it the oldest are
// dropped, so a flood never grows memory. Nothing here blocks except WaitReadable.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace sortie::hw::mavlink {

struct EndpointAddress {
  enum class Kind { kUdpListen, kUdpConnect, kSerial };
  Kind kind = Kind::kUdpListen;
  std::string host;  // UDP: address (IPv4 or IPv6 literal)
  std::uint16_t port = 0;
  std::string device;  // serial: /dev/...
  unsigned baud = 57600;
};

// Parses an endpoint string; nullopt with *error saying what was expected on a malformed one.
std::optional<EndpointAddress> ParseEndpoint(std::string_view text, std::string* error);

class Transport {
 public:
  static constexpr std::size_t kMaxQueuedBytes = 1 << 16;

  virtual ~Transport() = default;
  // Sends bytes (one frame); false when there is no peer yet or the OS refused.
  virtual bool Send(std::span<const std::uint8_t> bytes) = 0;
  // Moves whatever has arrived into `out` (at most out.size() bytes); never blocks.
  virtual std::size_t Receive(std::span<std::uint8_t> out) = 0;
  // Waits at most timeout_s for bytes to arrive; true when some are queued. This is the only
  // blocking call, for loops that would otherwise spin.
  virtual bool WaitReadable(double timeout_s) = 0;
  // For logs and errors: "udp 127.0.0.1:14540 (peer 127.0.0.1:14580)".
  virtual std::string Describe() const = 0;
  // The bound local UDP port (0 for serial).
  virtual std::uint16_t LocalPort() const = 0;
};

// Opens the endpoint; nullptr with *error (naming the endpoint and the OS's reason) on failure.
std::unique_ptr<Transport> OpenTransport(const EndpointAddress& address, std::string* error);

}  // namespace sortie::hw::mavlink
