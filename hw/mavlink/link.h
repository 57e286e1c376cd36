// One MAVLink link: a transport, the streaming parser, this side's identity and sequence
// counter, and optional signing. Sends typed messages and hands received ones to a callback.
//
// Threads: Send may be called from any thread, concurrently with Poll and WaitReadable on the
// owner's thread (the setpoint sender of hw/mavlink/mavlink_autopilot.h does). Poll and
// WaitReadable belong to one thread at a time.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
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

  // A copy, consistent at the time of the call.
  LinkStatistics statistics() const;
  Transport& transport() { return *transport_; }
  const LinkConfig& config() const { return config_; }

 private:
  std::unique_ptr<Transport> transport_;
  const Clock& clock_;
  LinkConfig config_;
  mutable std::mutex send_mutex_;     // sequence_, last_timestamp_, statistics_.sent/failures
  mutable std::mutex receive_mutex_;  // parser_, last_peer_sequence_, statistics_.sequence_gaps
  FrameParser parser_;
  std::uint8_t sequence_ = 0;
  std::uint64_t last_timestamp_ = 0;
  std::optional<std::uint8_t> last_peer_sequence_;
  LinkStatistics statistics_;
};

}  // namespace sortie::hw::mavlink
