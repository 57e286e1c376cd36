// libFuzzer harness over the MAVLink streaming parser and decoder (hw/mavlink/codec.h): any
// bytes, split anywhere, must give frames without crashing, hanging or tripping ASan/UBSan; the
// parser's buffer must never exceed one maximal frame; and every accepted frame must re-encode
// to a frame that decodes to the same payload (the codec is its own inverse).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "hw/mavlink/codec.h"

namespace mavlink = sortie::hw::mavlink;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The first byte chooses the chunk size (the split points of a serial stream) and signing.
  const std::size_t chunk = 1 + data[0] % 64;
  mavlink::ParserConfig config;
  if (data[0] & 0x80) {
    mavlink::SecretKey key{};
    key.fill(0x5A);
    config.key = key;
    config.require_signature = (data[0] & 0x40) != 0;
  }
  mavlink::FrameParser parser(config);
  const std::span<const std::uint8_t> input(data + 1, size - 1);
  for (std::size_t at = 0; at < input.size(); at += chunk) {
    parser.Feed(input.subspan(at, std::min(chunk, input.size() - at)),
                [&](const mavlink::Frame& frame) {
                  const auto message = mavlink::DecodeMessage(frame);
                  if (!message) std::abort();  // the parser only accepts known ids
                  const auto again = mavlink::EncodeAny(*message, frame.header);
                  mavlink::FrameParser check;
                  int frames = 0;
                  check.Feed(again, [&](const mavlink::Frame& f) {
                    ++frames;
                    const auto decoded = mavlink::DecodeMessage(f);
                    if (!decoded || decoded->index() != message->index()) std::abort();
                    // Same bytes once both are zero-filled to the full length.
                    std::array<std::uint8_t, 255> a{}, b{};
                    const auto info = mavlink::FindMessageInfo(f.header.message_id);
                    std::memcpy(a.data(), frame.payload.data(),
                                std::min<std::size_t>(frame.payload_length, info->max_length));
                    std::memcpy(b.data(), f.payload.data(), f.payload_length);
                    if (a != b) std::abort();
                  });
                  if (frames != 1) std::abort();
                });
    if (parser.buffered() > mavlink::kMaxFrameLength) std::abort();
  }
  return 0;
}
