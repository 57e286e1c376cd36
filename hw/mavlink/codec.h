// MAVLink framing: v2 frames (with CRC_EXTRA, trailing-zero payload truncation, sequence
// numbers and optional signing) out; v2 and v1 frames in, through a streaming parser with a
// fixed buffer that survives garbage, truncated and oversized frames.
//
// Wire facts (mavlink.io "Serialization" and "Message signing"):
//   v2: 0xFD len incompat compat seq sysid compid msgid[3] payload[len] crc[2] (signature[13])
//   v1: 0xFE len seq sysid compid msgid payload[len] crc[2]
//   crc = X.25 over the frame after the start byte up to the payload's end, then CRC_EXTRA.
//   signature = link_id, timestamp (48 bit, 10 µs units since 2015-01-01), then the first 6
//   bytes of SHA-256(secret_key[32] + frame from the start byte through the timestamp).
// A v2 payload drops its trailing zero bytes but keeps at least one (the receiver zero-fills).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "hw/mavlink/messages.h"

namespace sortie::hw::mavlink {

inline constexpr std::uint8_t kStartV2 = 0xFD;
inline constexpr std::uint8_t kStartV1 = 0xFE;
inline constexpr std::uint8_t kIncompatSigned = 0x01;
inline constexpr std::size_t kHeaderLengthV2 = 10;  // including the start byte
inline constexpr std::size_t kHeaderLengthV1 = 6;
inline constexpr std::size_t kSignatureLength = 13;
inline constexpr std::size_t kMaxFrameLength = kHeaderLengthV2 + 255 + 2 + kSignatureLength;

using SecretKey = std::array<std::uint8_t, 32>;

// Who sends a frame, and its place in the sender's sequence.
struct FrameHeader {
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 0;
  std::uint8_t component_id = 0;
  std::uint32_t message_id = 0;
};

// Signing parameters for one outgoing frame.
struct SignatureParameters {
  SecretKey key{};
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;  // 48-bit, 10 µs units since 2015-01-01 00:00 UTC
};

// A frame as received: header, the payload as it came on the wire (truncated, not zero-filled)
// and, when signed, the signature fields.
struct Frame {
  int version = 2;  // 1 or 2
  FrameHeader header;
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t payload_length = 0;
  std::array<std::uint8_t, 255> payload{};
  bool is_signed = false;
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;
  std::array<std::uint8_t, 6> signature{};
};

// ---- Payload (de)serialisation from the message table ---------------------------------------

namespace detail {
template <typename T>
void PutLittleEndian(T value, std::uint8_t* out) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  std::memcpy(out, bytes, sizeof(T));
}
template <typename T>
T GetLittleEndian(const std::uint8_t* in) {
  std::uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, in, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}
template <typename Value>
void PutValue(const Value& value, std::uint8_t* out) {
  using Shape = FieldShape<Value>;
  if constexpr (Shape::kCount == 1) {
    PutLittleEndian(value, out);
  } else {
    for (std::size_t i = 0; i < Shape::kCount; ++i) {
      PutLittleEndian(value[i], out + i * sizeof(typename Shape::Element));
    }
  }
}
template <typename Value>
void GetValue(Value& value, const std::uint8_t* in) {
  using Shape = FieldShape<Value>;
  if constexpr (Shape::kCount == 1) {
    value = GetLittleEndian<Value>(in);
  } else {
    for (std::size_t i = 0; i < Shape::kCount; ++i) {
      value[i] = GetLittleEndian<typename Shape::Element>(in + i * sizeof(typename Shape::Element));
    }
  }
}
}  // namespace detail

// The full (untruncated) payload of a message; returns its length (MaxPayloadLength).
template <typename Message>
std::size_t SerializePayload(const Message& message, std::span<std::uint8_t, 255> out) {
  std::size_t offset = 0;
  ForEachFieldSpec<Message>([&](const auto& field) {
    const auto& value = message.*field.member;
    detail::PutValue(value, out.data() + offset);
    offset += WireSize<std::remove_cvref_t<decltype(value)>>();
  });
  return offset;
}

// A message from a payload of any length: missing bytes read as zero (v2 truncation, absent
// extensions), bytes beyond the known fields are ignored (a newer dialect's extensions).
template <typename Message>
Message DeserializePayload(std::span<const std::uint8_t> payload) {
  std::array<std::uint8_t, 255> full{};
  std::memcpy(full.data(), payload.data(), std::min<std::size_t>(payload.size(), full.size()));
  Message message;
  std::size_t offset = 0;
  ForEachFieldSpec<Message>([&](const auto& field) {
    auto& value = message.*field.member;
    detail::GetValue(value, full.data() + offset);
    offset += WireSize<std::remove_cvref_t<decltype(value)>>();
  });
  return message;
}

// ---- Frames ---------------------------------------------------------------------------------

// CRC over the frame bytes after the start byte through the payload, then CRC_EXTRA.
std::uint16_t FrameCrc(std::span<const std::uint8_t> header_and_payload_after_start,
                       std::uint8_t crc_extra);

// The 6-byte signature of a signed v2 frame: `frame` runs from the start byte through the
// timestamp (everything but the 6 signature bytes).
std::array<std::uint8_t, 6> ComputeSignature(const SecretKey& key,
                                             std::span<const std::uint8_t> frame);

// A v2 frame from a payload: truncates trailing zeros (keeping one byte), appends the CRC and,
// when `signing` is given, the signature. The payload must be the message's full payload.
std::vector<std::uint8_t> EncodeFrameV2(const FrameHeader& header,
                                        std::span<const std::uint8_t> payload,
                                        std::uint8_t crc_extra,
                                        const SignatureParameters* signing = nullptr);

// A v1 frame (message id < 256, base fields only). sortie never sends v1; tests and tools do.
std::vector<std::uint8_t> EncodeFrameV1(const FrameHeader& header,
                                        std::span<const std::uint8_t> payload,
                                        std::uint8_t crc_extra);

template <typename Message>
std::vector<std::uint8_t> EncodeMessage(const Message& message, FrameHeader header,
                                        const SignatureParameters* signing = nullptr) {
  std::array<std::uint8_t, 255> payload{};
  const std::size_t length = SerializePayload(message, std::span<std::uint8_t, 255>(payload));
  header.message_id = Message::kId;
  return EncodeFrameV2(header, std::span<const std::uint8_t>(payload.data(), length),
                       Message::kCrcExtra, signing);
}

std::vector<std::uint8_t> EncodeAny(const AnyMessage& message, FrameHeader header,
                                    const SignatureParameters* signing = nullptr);

// The message a frame carries, or nullopt when sortie does not know its id.
std::optional<AnyMessage> DecodeMessage(const Frame& frame);

// ---- Streaming parser ------------------------------------------------------------------------

struct ParserStatistics {
  std::uint64_t frames = 0;             // accepted frames
  std::uint64_t bytes_discarded = 0;    // bytes skipped while looking for a start byte
  std::uint64_t crc_errors = 0;         // CRC mismatch
  std::uint64_t unknown_messages = 0;   // a message id sortie does not know (CRC unverifiable)
  std::uint64_t signature_errors = 0;   // signed frame that did not verify
  std::uint64_t unsigned_rejected = 0;  // unsigned frame while signatures are required
  std::uint64_t incompatible = 0;       // unknown incompatibility flags
};

struct ParserConfig {
  // With a key: signed frames must verify. require_signature also drops unsigned frames.
  std::optional<SecretKey> key;
  bool require_signature = false;
};

// Accepts a byte stream (UDP datagrams or a serial stream, split anywhere) and emits complete,
// CRC-checked frames of known messages. Memory is one frame buffer (kMaxFrameLength bytes) no
// matter what arrives. A frame whose CRC fails is not trusted even for its length: the parser
// re-scans from the byte after its start byte, so a good frame hidden behind garbage is found.
class FrameParser {
 public:
  explicit FrameParser(ParserConfig config = {}) : config_(std::move(config)) {}

  // Feeds bytes; calls on_frame for every accepted frame, in order.
  void Feed(std::span<const std::uint8_t> bytes, const std::function<void(const Frame&)>& on_frame);

  const ParserStatistics& statistics() const { return statistics_; }
  // Bytes held waiting for the rest of a frame (at most kMaxFrameLength).
  std::size_t buffered() const { return length_; }

 private:
  // Tries to take one frame from the buffer's start. Returns true when progress was made.
  bool TakeFrame(const std::function<void(const Frame&)>& on_frame);
  void Discard(std::size_t count);

  ParserConfig config_;
  ParserStatistics statistics_;
  std::array<std::uint8_t, kMaxFrameLength> buffer_{};
  std::size_t length_ = 0;
};

}  // namespace sortie::hw::mavlink
