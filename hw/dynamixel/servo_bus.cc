#include "hw/dynamixel/servo_bus.h"

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/write.hpp>
#include <system_error>

namespace sortie::hw::dynamixel {

namespace asio = boost::asio;

namespace {
Reply Failed(std::uint8_t id, ExchangeResult result) {
  Reply reply;
  reply.id = id;
  reply.result = result;
  return reply;
}
}  // namespace

struct ServoBus::Port {
  asio::io_context io;
  asio::serial_port serial{io};
};

std::string_view ToString(ExchangeResult result) {
  switch (result) {
    case ExchangeResult::kOk:
      return "ok";
    case ExchangeResult::kTimeout:
      return "no answer within the response timeout";
    case ExchangeResult::kCrcMismatch:
      return "status packet with a wrong CRC";
    case ExchangeResult::kStatusError:
      return "status packet with an error number";
    case ExchangeResult::kWrongAnswer:
      return "unexpected status packet";
    case ExchangeResult::kPortError:
      return "serial port error";
  }
  return "unknown";
}

ServoBus::ServoBus(ServoBusConfig config)
    : config_(std::move(config)), port_(std::make_unique<Port>()) {
  boost::system::error_code error;
  port_->serial.open(config_.port, error);
  if (error) {
    throw std::system_error(error.value(), std::generic_category(),
                            "cannot open servo bus port " + config_.port);
  }
  using asio::serial_port_base;
  port_->serial.set_option(serial_port_base::baud_rate(config_.baud_rate), error);
  port_->serial.set_option(serial_port_base::character_size(8), error);
  port_->serial.set_option(serial_port_base::parity(serial_port_base::parity::none), error);
  port_->serial.set_option(serial_port_base::stop_bits(serial_port_base::stop_bits::one), error);
  port_->serial.set_option(serial_port_base::flow_control(serial_port_base::flow_control::none),
                           error);
}

ServoBus::~ServoBus() = default;

bool ServoBus::Send(const Bytes& packet) {
  // Anything still in the receiver or the port is a late answer to an earlier exchange.
  receiver_.Clear();
  std::array<std::uint8_t, 256> scratch{};
  while (true) {
    bool done = false;
    std::size_t count = 0;
    port_->serial.async_read_some(asio::buffer(scratch),
                                  [&](const boost::system::error_code& error, std::size_t n) {
                                    done = true;
                                    count = error ? 0 : n;
                                  });
    port_->io.restart();
    port_->io.poll();
    if (!done) {
      port_->serial.cancel();
      port_->io.restart();
      port_->io.run();
      break;
    }
    if (count == 0) break;
  }
  boost::system::error_code error;
  asio::write(port_->serial, asio::buffer(packet), error);
  ++counters_.exchanges;
  return !error;
}

Reply ServoBus::Receive(std::uint8_t id, std::chrono::steady_clock::time_point deadline) {
  Reply reply = ReceiveAny(deadline);
  if (reply.result != ExchangeResult::kTimeout && reply.result != ExchangeResult::kPortError &&
      reply.id != id) {
    reply.result = ExchangeResult::kWrongAnswer;
  }
  if (reply.result == ExchangeResult::kTimeout || reply.result == ExchangeResult::kPortError) {
    reply.id = id;
  }
  return reply;
}

Reply ServoBus::ReceiveAny(std::chrono::steady_clock::time_point deadline) {
  Reply reply;
  std::array<std::uint8_t, 256> scratch{};
  while (true) {
    PacketReceiver::Result next = receiver_.Next();
    while (next.event == PacketReceiver::Event::kMalformed) {
      ++counters_.malformed;
      next = receiver_.Next();
    }
    if (next.event == PacketReceiver::Event::kCrcMismatch) {
      ++counters_.crc_mismatches;
      reply.id = next.packet.id;
      reply.result = ExchangeResult::kCrcMismatch;
      return reply;
    }
    if (next.event == PacketReceiver::Event::kPacket) {
      const Packet& packet = next.packet;
      if (!packet.is_status()) continue;  // our own instruction echoed on a half-duplex line
      reply.id = packet.id;
      reply.alert = packet.alert();
      reply.status_error = packet.status_error();
      reply.data = packet.parameters;
      reply.result = reply.status_error == StatusError::kNone ? ExchangeResult::kOk
                                                              : ExchangeResult::kStatusError;
      return reply;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      ++counters_.timeouts;
      reply.result = ExchangeResult::kTimeout;
      return reply;
    }
    bool done = false;
    boost::system::error_code read_error;
    std::size_t count = 0;
    port_->serial.async_read_some(asio::buffer(scratch),
                                  [&](const boost::system::error_code& error, std::size_t n) {
                                    done = true;
                                    read_error = error;
                                    count = n;
                                  });
    port_->io.restart();
    port_->io.run_until(deadline);
    if (!done) {
      port_->serial.cancel();
      port_->io.restart();
      port_->io.run();  // completes the cancelled read
      ++counters_.timeouts;
      reply.result = ExchangeResult::kTimeout;
      return reply;
    }
    if (read_error && read_error != asio::error::operation_aborted) {
      reply.result = ExchangeResult::kPortError;
      return reply;
    }
    receiver_.Feed(std::span<const std::uint8_t>(scratch.data(), count));
  }
}

Reply ServoBus::Ping(std::uint8_t id) {
  if (!Send(EncodeInstruction(id, Instruction::kPing, {}))) {
    return Failed(id, ExchangeResult::kPortError);
  }
  Reply reply = Receive(id, std::chrono::steady_clock::now() + config_.response_timeout);
  if (reply.ok() && reply.data.size() != 3) reply.result = ExchangeResult::kWrongAnswer;
  return reply;
}

Reply ServoBus::Read(std::uint8_t id, std::uint16_t address, std::uint16_t size) {
  if (!Send(EncodeInstruction(id, Instruction::kRead, ReadParameters(address, size)))) {
    return Failed(id, ExchangeResult::kPortError);
  }
  Reply reply = Receive(id, std::chrono::steady_clock::now() + config_.response_timeout);
  if (reply.ok() && reply.data.size() != size) reply.result = ExchangeResult::kWrongAnswer;
  return reply;
}

Reply ServoBus::Write(std::uint8_t id, std::uint16_t address, std::span<const std::uint8_t> data) {
  if (!Send(EncodeInstruction(id, Instruction::kWrite, WriteParameters(address, data)))) {
    return Failed(id, ExchangeResult::kPortError);
  }
  return Receive(id, std::chrono::steady_clock::now() + config_.response_timeout);
}

std::vector<Reply> ServoBus::SyncRead(std::uint16_t address, std::uint16_t size,
                                      std::span<const std::uint8_t> ids) {
  std::vector<Reply> replies;
  if (!Send(EncodeInstruction(kBroadcastId, Instruction::kSyncRead,
                              SyncReadParameters(address, size, ids)))) {
    for (std::uint8_t id : ids) replies.push_back(Failed(id, ExchangeResult::kPortError));
    return replies;
  }
  // Answers come in the order of `ids`; a silent servo costs one response timeout, after which
  // the others are still collected. A packet whose CRC fails is attributed to the ID in its
  // header (which the CRC does not vouch for, so only if that ID was asked).
  for (std::uint8_t id : ids) replies.push_back(Failed(id, ExchangeResult::kTimeout));
  std::size_t pending = ids.size();
  while (pending > 0) {
    Reply reply = ReceiveAny(std::chrono::steady_clock::now() + config_.response_timeout);
    if (reply.result == ExchangeResult::kTimeout || reply.result == ExchangeResult::kPortError) {
      break;
    }
    for (Reply& slot : replies) {
      if (slot.id == reply.id && slot.result == ExchangeResult::kTimeout) {
        if (reply.ok() && reply.data.size() != size) reply.result = ExchangeResult::kWrongAnswer;
        slot = std::move(reply);
        --pending;
        break;
      }
    }
  }
  return replies;
}

ExchangeResult ServoBus::SyncWrite(std::uint16_t address, std::uint16_t size,
                                   std::span<const SyncWriteItem> items) {
  for (const SyncWriteItem& item : items) {
    if (item.data.size() != size) return ExchangeResult::kWrongAnswer;
  }
  return Send(EncodeInstruction(kBroadcastId, Instruction::kSyncWrite,
                                SyncWriteParameters(address, size, items)))
             ? ExchangeResult::kOk
             : ExchangeResult::kPortError;
}

}  // namespace sortie::hw::dynamixel
