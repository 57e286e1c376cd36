#include "hw/mavlink/codec.h"

#include <openssl/evp.h>

#include <memory>

namespace sortie::hw::mavlink {

std::uint16_t FrameCrc(std::span<const std::uint8_t> header_and_payload_after_start,
                       std::uint8_t crc_extra) {
  std::uint16_t crc = kCrcInit;
  for (std::uint8_t byte : header_and_payload_after_start) crc = CrcAccumulate(byte, crc);
  return CrcAccumulate(crc_extra, crc);
}

std::array<std::uint8_t, 6> ComputeSignature(const SecretKey& key,
                                             std::span<const std::uint8_t> frame) {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> context(EVP_MD_CTX_new(),
                                                                  &EVP_MD_CTX_free);
  std::array<std::uint8_t, EVP_MAX_MD_SIZE> digest{};
  unsigned int digest_length = 0;
  // EVP calls fail only on allocation failure; an all-zero signature then never verifies.
  std::array<std::uint8_t, 6> signature{};
  if (context && EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr) == 1 &&
      EVP_DigestUpdate(context.get(), key.data(), key.size()) == 1 &&
      EVP_DigestUpdate(context.get(), frame.data(), frame.size()) == 1 &&
      EVP_DigestFinal_ex(context.get(), digest.data(), &digest_length) == 1) {
    std::copy_n(digest.begin(), signature.size(), signature.begin());
  }
  return signature;
}

std::vector<std::uint8_t> EncodeFrameV2(const FrameHeader& header,
                                        std::span<const std::uint8_t> payload,
                                        std::uint8_t crc_extra,
                                        const SignatureParameters* signing) {
  std::size_t length = std::min<std::size_t>(payload.size(), 255);
  while (length > 1 && payload[length - 1] == 0) --length;  // truncation keeps one byte
  std::vector<std::uint8_t> frame;
  frame.reserve(kHeaderLengthV2 + length + 2 + (signing ? kSignatureLength : 0));
  frame.push_back(kStartV2);
  frame.push_back(static_cast<std::uint8_t>(length));
  frame.push_back(signing ? kIncompatSigned : 0);
  frame.push_back(0);  // compat flags
  frame.push_back(header.sequence);
  frame.push_back(header.system_id);
  frame.push_back(header.component_id);
  frame.push_back(static_cast<std::uint8_t>(header.message_id & 0xFF));
  frame.push_back(static_cast<std::uint8_t>((header.message_id >> 8) & 0xFF));
  frame.push_back(static_cast<std::uint8_t>((header.message_id >> 16) & 0xFF));
  frame.insert(frame.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(length));
  const std::uint16_t crc = FrameCrc(std::span<const std::uint8_t>(frame).subspan(1), crc_extra);
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  if (signing) {
    frame.push_back(signing->link_id);
    for (int i = 0; i < 6; ++i) {
      frame.push_back(static_cast<std::uint8_t>((signing->timestamp >> (8 * i)) & 0xFF));
    }
    const auto signature = ComputeSignature(signing->key, frame);
    frame.insert(frame.end(), signature.begin(), signature.end());
  }
  return frame;
}

std::vector<std::uint8_t> EncodeFrameV1(const FrameHeader& header,
                                        std::span<const std::uint8_t> payload,
                                        std::uint8_t crc_extra) {
  std::vector<std::uint8_t> frame;
  frame.push_back(kStartV1);
  frame.push_back(static_cast<std::uint8_t>(payload.size()));
  frame.push_back(header.sequence);
  frame.push_back(header.system_id);
  frame.push_back(header.component_id);
  frame.push_back(static_cast<std::uint8_t>(header.message_id & 0xFF));
  frame.insert(frame.end(), payload.begin(), payload.end());
  const std::uint16_t crc = FrameCrc(std::span<const std::uint8_t>(frame).subspan(1), crc_extra);
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  return frame;
}

std::vector<std::uint8_t> EncodeAny(const AnyMessage& message, FrameHeader header,
                                    const SignatureParameters* signing) {
  return std::visit([&](const auto& m) { return EncodeMessage(m, header, signing); }, message);
}

namespace {

template <typename... Messages>
std::optional<AnyMessage> DecodeById(const Frame& frame, MessageList<Messages...>) {
  std::optional<AnyMessage> result;
  const std::span<const std::uint8_t> payload(frame.payload.data(), frame.payload_length);
  ((frame.header.message_id == Messages::kId
        ? (void)(result = AnyMessage(DeserializePayload<Messages>(payload)))
        : (void)0),
   ...);
  return result;
}

}  // namespace

std::optional<AnyMessage> DecodeMessage(const Frame& frame) {
  return DecodeById(frame, SortieMessages{});
}

void FrameParser::Feed(std::span<const std::uint8_t> bytes,
                       const std::function<void(const Frame&)>& on_frame) {
  std::size_t consumed = 0;
  while (consumed < bytes.size()) {
    const std::size_t take = std::min(bytes.size() - consumed, buffer_.size() - length_);
    std::memcpy(buffer_.data() + length_, bytes.data() + consumed, take);
    length_ += take;
    consumed += take;
    while (TakeFrame(on_frame)) {
    }
    // A full buffer always holds a complete candidate frame, so TakeFrame made room; this guard
    // only keeps the loop finite should that reasoning ever be wrong.
    if (length_ == buffer_.size()) Discard(1);
  }
}

void FrameParser::Discard(std::size_t count) {
  count = std::min(count, length_);
  std::memmove(buffer_.data(), buffer_.data() + count, length_ - count);
  length_ -= count;
}

bool FrameParser::TakeFrame(const std::function<void(const Frame&)>& on_frame) {
  if (length_ == 0) return false;
  if (buffer_[0] != kStartV2 && buffer_[0] != kStartV1) {
    std::size_t skip = 1;
    while (skip < length_ && buffer_[skip] != kStartV2 && buffer_[skip] != kStartV1) ++skip;
    statistics_.bytes_discarded += skip;
    Discard(skip);
    return true;
  }
  const bool v2 = buffer_[0] == kStartV2;
  const std::size_t header_length = v2 ? kHeaderLengthV2 : kHeaderLengthV1;
  if (length_ < header_length) return false;
  const std::size_t payload_length = buffer_[1];
  const std::uint8_t incompat = v2 ? buffer_[2] : 0;
  const bool is_signed = (incompat & kIncompatSigned) != 0;
  const std::size_t total = header_length + payload_length + 2 + (is_signed ? kSignatureLength : 0);
  if ((incompat & ~kIncompatSigned) != 0) {
    ++statistics_.incompatible;
    Discard(1);
    return true;
  }
  Frame frame;
  frame.version = v2 ? 2 : 1;
  frame.incompat_flags = incompat;
  frame.compat_flags = v2 ? buffer_[3] : 0;
  frame.header.sequence = buffer_[v2 ? 4 : 2];
  frame.header.system_id = buffer_[v2 ? 5 : 3];
  frame.header.component_id = buffer_[v2 ? 6 : 4];
  frame.header.message_id = v2 ? static_cast<std::uint32_t>(buffer_[7]) |
                                     (static_cast<std::uint32_t>(buffer_[8]) << 8) |
                                     (static_cast<std::uint32_t>(buffer_[9]) << 16)
                               : buffer_[5];
  const MessageInfo* info = FindMessageInfo(frame.header.message_id);
  if (info == nullptr) {
    ++statistics_.unknown_messages;
    Discard(1);
    return true;
  }
  if (length_ < total) return false;  // wait for the rest
  const std::uint16_t crc = FrameCrc(
      std::span<const std::uint8_t>(buffer_.data() + 1, header_length - 1 + payload_length),
      info->crc_extra);
  const std::size_t crc_at = header_length + payload_length;
  const std::uint16_t received_crc = static_cast<std::uint16_t>(
      buffer_[crc_at] | (static_cast<std::uint16_t>(buffer_[crc_at + 1]) << 8));
  if (crc != received_crc) {
    ++statistics_.crc_errors;
    Discard(1);
    return true;
  }
  if (is_signed) {
    const std::size_t at = crc_at + 2;
    frame.is_signed = true;
    frame.link_id = buffer_[at];
    frame.timestamp = 0;
    for (int i = 0; i < 6; ++i) {
      frame.timestamp |= static_cast<std::uint64_t>(buffer_[at + 1 + i]) << (8 * i);
    }
    std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(at + 7), 6, frame.signature.begin());
    if (config_.key) {
      const auto expected =
          ComputeSignature(*config_.key, std::span<const std::uint8_t>(buffer_.data(), total - 6));
      if (expected != frame.signature) {
        ++statistics_.signature_errors;
        Discard(total);
        return true;
      }
    }
  } else if (config_.require_signature) {
    ++statistics_.unsigned_rejected;
    Discard(total);
    return true;
  }
  frame.payload_length = static_cast<std::uint8_t>(payload_length);
  std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(header_length), payload_length,
              frame.payload.begin());
  Discard(total);
  ++statistics_.frames;
  on_frame(frame);
  return true;
}

}  // namespace sortie::hw::mavlink
