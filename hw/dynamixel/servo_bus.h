// A DYNAMIXEL Protocol 2.0 bus on a serial port (Boost.Asio serial_port): one instruction out,
// its status packet(s) back, each exchange bounded by a response timeout. Used by one thread (the
// control loop); calls block for at most `response_timeout` per expected status packet.
//
// Errors are values: a missing answer is kTimeout, a status packet whose CRC does not match is
// kCrcMismatch (the exchange is over; the caller decides whether to retry), a status packet with a
// non-zero error number is kStatusError. The alert bit of every status packet is reported in
// `alert` whatever the result, so that the caller reads the device's Hardware Error Status.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hw/dynamixel/protocol.h"

namespace sortie::hw::dynamixel {

struct ServoBusConfig {
  std::string port;  // e.g. /dev/ttyUSB0, or a pseudo-terminal's slave path
  unsigned baud_rate = 57600;
  std::chrono::milliseconds response_timeout{20};
};

enum class ExchangeResult {
  kOk,
  kTimeout,      // no (complete) status packet within the response timeout
  kCrcMismatch,  // a status packet arrived with a wrong CRC
  kStatusError,  // the device answered with an error number (see `status_error`)
  kWrongAnswer,  // a status packet from another ID, or of the wrong length
  kPortError,    // the port could not be read or written
};
std::string_view ToString(ExchangeResult result);

struct Reply {
  std::uint8_t id = 0;
  ExchangeResult result = ExchangeResult::kTimeout;
  bool alert = false;
  StatusError status_error = StatusError::kNone;
  Bytes data;  // READ/SYNC_READ: the bytes read; PING: model number (2) and firmware (1)

  bool ok() const { return result == ExchangeResult::kOk; }
};

// Counters of everything that went wrong on the bus since it was opened.
struct BusCounters {
  std::uint64_t exchanges = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t crc_mismatches = 0;
  std::uint64_t malformed = 0;
};

class ServoBus {
 public:
  // Opens and configures the port (raw 8N1 at the baud rate). Throws std::system_error with the
  // port's name when it cannot be opened.
  explicit ServoBus(ServoBusConfig config);
  ~ServoBus();
  ServoBus(const ServoBus&) = delete;
  ServoBus& operator=(const ServoBus&) = delete;

  Reply Ping(std::uint8_t id);
  Reply Read(std::uint8_t id, std::uint16_t address, std::uint16_t size);
  Reply Write(std::uint8_t id, std::uint16_t address, std::span<const std::uint8_t> data);
  // One instruction to the broadcast ID; one reply per ID, in the order of `ids`. A servo that
  // does not answer in time is kTimeout and the remaining ones are still awaited.
  std::vector<Reply> SyncRead(std::uint16_t address, std::uint16_t size,
                              std::span<const std::uint8_t> ids);
  // Broadcast: no status packets come back (only the write can fail).
  ExchangeResult SyncWrite(std::uint16_t address, std::uint16_t size,
                           std::span<const SyncWriteItem> items);

  const BusCounters& counters() const { return counters_; }
  const ServoBusConfig& config() const { return config_; }

 private:
  struct Port;
  bool Send(const Bytes& packet);
  // The next status packet from `id` before the deadline.
  Reply Receive(std::uint8_t id, std::chrono::steady_clock::time_point deadline);
  // The next status packet from any ID (its id in the reply) before the deadline.
  Reply ReceiveAny(std::chrono::steady_clock::time_point deadline);

  ServoBusConfig config_;
  std::unique_ptr<Port> port_;
  PacketReceiver receiver_;
  BusCounters counters_;
};

}  // namespace sortie::hw::dynamixel
