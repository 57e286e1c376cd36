// One MAVLink link: a transport, the streaming parser, this side's identity and sequence
// counter, and optional signing. Sends typed messages and hands received ones to a callback.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "hw/mavlink/clock.h"
#include "hw/mavlink/codec.h"
#include "hw/mavlink/transport.h"

namespace sortie::hw::mavlink {

struct LinkConfig {
  std::uint8_t system_id = 245;
  std::uint8_t component_id = 191;  // MAV_COMP_ID_ONBOARD_COMPUTER
  // Signing: outgoing frames signed with this key, incoming ones must verify.
  std::optional<SecretKey> signing_key;
  std::uint8_t link_id = 0;
  bool accept_unsigned = false;  // with a key: also accept unsigned frames (mixed networks)
  // Signature timestamps (10 µs since 2015-01-01) at clock time zero; the app sets it from the
  // system clock once at start-up. Timestamps are kept strictly increasing.
  std::uint64_t signing_timestamp_at_zero = 0;
};

struct ReceivedMessage {
  FrameHeader header;
  int version = 2;
  bool is_signed = false;
  AnyMessage message;
};

struct LinkStatistics {
  ParserStatistics parser;
  std::uint64_t sent = 0;
  std::uint64_t send_failures = 0;  // no peer yet, or the OS refused
  std::uint64_t sequence_gaps = 0;  // frames the peer sent that never arrived (by sequence)
};

class Link {
 public:
  Link(std::unique_ptr<Transport> transport, const Clock& clock, LinkConfig config);

  template <typename Message>
  bool Send(const Message& message) {
    return SendAny(AnyMessage(message));
  }
  bool SendAny(const AnyMessage& message);

  // Reads everything that has arrived; calls on_message per decoded message. Returns the count.
  int Poll(const std::function<void(const ReceivedMessage&)>& on_message);
  // Blocks at most timeout_s for bytes (bounded waits in loops).
  bool WaitReadable(double timeout_s) { return transport_->WaitReadable(timeout_s); }

  const LinkStatistics& statistics() const;
  Transport& transport() { return *transport_; }
  const LinkConfig& config() const { return config_; }

 private:
  std::unique_ptr<Transport> transport_;
  const Clock& clock_;
  LinkConfig config_;
  FrameParser parser_;
  std::uint8_t sequence_ = 0;
  std::uint64_t last_timestamp_ = 0;
  std::optional<std::uint8_t> last_peer_sequence_;
  mutable LinkStatistics statistics_;
};

}  // namespace sortie::hw::mavlink
