#include "hw/mavlink/link.h"

#include <algorithm>
#include <cmath>

namespace sortie::hw::mavlink {

Link::Link(std::unique_ptr<Transport> transport, const Clock& clock, LinkConfig config)
    : transport_(std::move(transport)),
      clock_(clock),
      config_(std::move(config)),
      parser_(ParserConfig{config_.signing_key,
                           config_.signing_key.has_value() && !config_.accept_unsigned}) {}

bool Link::SendAny(const AnyMessage& message) {
  const std::lock_guard lock(send_mutex_);
  FrameHeader header;
  header.sequence = sequence_++;
  header.system_id = config_.system_id;
  header.component_id = config_.component_id;
  std::vector<std::uint8_t> frame;
  if (config_.signing_key) {
    SignatureParameters signing;
    signing.key = *config_.signing_key;
    signing.link_id = config_.link_id;
    const double now = std::max(0.0, clock_.Now());
    const std::uint64_t from_clock =
        config_.signing_timestamp_at_zero + static_cast<std::uint64_t>(std::floor(now * 1e5));
    last_timestamp_ = std::max(from_clock, last_timestamp_ + 1);
    signing.timestamp = last_timestamp_ & 0xFFFFFFFFFFFFull;
    frame = EncodeAny(message, header, &signing);
  } else {
    frame = EncodeAny(message, header);
  }
  const bool ok = transport_->Send(frame);
  ok ? ++statistics_.sent : ++statistics_.send_failures;
  return ok;
}

int Link::Poll(const std::function<void(const ReceivedMessage&)>& on_message) {
  // Decoded under the receive lock, handed over without it: a handler may Send.
  std::vector<ReceivedMessage> received;
  {
    const std::lock_guard lock(receive_mutex_);
    std::array<std::uint8_t, 2048> chunk{};
    for (;;) {
      const std::size_t n = transport_->Receive(chunk);
      if (n == 0) break;
      parser_.Feed(std::span<const std::uint8_t>(chunk.data(), n), [&](const Frame& frame) {
        std::optional<AnyMessage> message = DecodeMessage(frame);
        if (!message) return;
        if (last_peer_sequence_) {
          const std::uint8_t expected = static_cast<std::uint8_t>(*last_peer_sequence_ + 1);
          statistics_.sequence_gaps += static_cast<std::uint8_t>(frame.header.sequence - expected);
        }
        last_peer_sequence_ = frame.header.sequence;
        received.push_back(
            ReceivedMessage{frame.header, frame.version, frame.is_signed, std::move(*message)});
      });
    }
  }
  for (const ReceivedMessage& message : received) on_message(message);
  return static_cast<int>(received.size());
}

LinkStatistics Link::statistics() const {
  LinkStatistics copy;
  {
    const std::lock_guard lock(receive_mutex_);
    copy.parser = parser_.statistics();
    copy.sequence_gaps = statistics_.sequence_gaps;
  }
  const std::lock_guard lock(send_mutex_);
  copy.sent = statistics_.sent;
  copy.send_failures = statistics_.send_failures;
  return copy;
}

}  // namespace sortie::hw::mavlink
