#include "hw/mavlink/codec.h"

#include <gtest/gtest.h>

#include <random>
#include <string_view>

namespace sortie::hw::mavlink {
namespace {

std::vector<std::uint8_t> Bytes(std::string_view text) {
  return std::vector<std::uint8_t>(text.begin(), text.end());
}

// Fills every field of a message with values from `random` (zero for some fields at random, so
// that truncation happens).
template <typename Message>
Message RandomMessage(std::mt19937_64& random) {
  Message message;
  ForEachFieldSpec<Message>([&](const auto& field) {
    auto& value = message.*field.member;
    using Value = std::remove_cvref_t<decltype(value)>;
    using Element = typename FieldShape<Value>::Element;
    auto draw = [&]() -> Element {
      if (random() % 4 == 0) return Element{};
      if constexpr (std::is_floating_point_v<Element>) {
        return static_cast<Element>(std::uniform_real_distribution<double>(-1e3, 1e3)(random));
      } else {
        return static_cast<Element>(random());
      }
    };
    if constexpr (FieldShape<Value>::kCount == 1) {
      value = draw();
    } else {
      for (auto& element : value) element = draw();
    }
  });
  return message;
}

template <typename Message>
bool SameFields(const Message& a, const Message& b) {
  bool same = true;
  ForEachFieldSpec<Message>(
      [&](const auto& field) { same = same && a.*field.member == b.*field.member; });
  return same;
}

std::vector<Frame> ParseAll(FrameParser& parser, std::span<const std::uint8_t> bytes) {
  std::vector<Frame> frames;
  parser.Feed(bytes, [&](const Frame& frame) { frames.push_back(frame); });
  return frames;
}

TEST(MavlinkCodecTest, CrcIsX25McrF4xxOfTheCheckString) {
  // CRC-16/MCRF4XX check value of "123456789".
  std::uint16_t crc = kCrcInit;
  for (std::uint8_t byte : Bytes("123456789")) crc = CrcAccumulate(byte, crc);
  EXPECT_EQ(crc, 0x6F91);
}

TEST(MavlinkCodecTest, CrcExtraOfEveryMessageFollowsFromItsFieldList) {
  // The table's constants are common.xml's; the static_assert in messages.h already ties them to
  // the field lists at compile time. This lists them so a failure names the message.
  for (const MessageInfo& info : kMessageInfos) {
    SCOPED_TRACE(std::string(info.name));
    EXPECT_LE(info.min_length, info.max_length);
  }
  EXPECT_EQ(ComputedCrcExtra<Heartbeat>(), 50);
  EXPECT_EQ(ComputedCrcExtra<SetAttitudeTarget>(), 49);
  EXPECT_EQ(ComputedCrcExtra<BatteryStatus>(), 154);
  EXPECT_EQ(MinPayloadLength<Heartbeat>(), 9u);
  EXPECT_EQ(MaxPayloadLength<BatteryStatus>(), 54u);
  EXPECT_EQ(MinPayloadLength<SetPositionTargetLocalNed>(), 53u);
}

template <typename... Messages>
void RoundTripAll(MessageList<Messages...>, std::mt19937_64& random) {
  (
      [&] {
        for (int trial = 0; trial < 50; ++trial) {
          const Messages sent = RandomMessage<Messages>(random);
          FrameHeader header{static_cast<std::uint8_t>(trial), 7, 42, 0};
          const auto bytes = EncodeMessage(sent, header);
          FrameParser parser;
          const auto frames = ParseAll(parser, bytes);
          ASSERT_EQ(frames.size(), 1u) << Messages::kName;
          EXPECT_EQ(frames[0].header.sequence, trial);
          EXPECT_EQ(frames[0].header.system_id, 7);
          EXPECT_EQ(frames[0].header.component_id, 42);
          EXPECT_EQ(frames[0].header.message_id, Messages::kId);
          const auto decoded = DecodeMessage(frames[0]);
          ASSERT_TRUE(decoded.has_value());
          const auto* message = std::get_if<Messages>(&*decoded);
          ASSERT_NE(message, nullptr) << Messages::kName;
          EXPECT_TRUE(SameFields(sent, *message)) << Messages::kName;
        }
      }(),
      ...);
}

TEST(MavlinkCodecTest, EveryMessageRoundTripsThroughFrameAndParser) {
  std::mt19937_64 random(18);
  RoundTripAll(SortieMessages{}, random);
}

TEST(MavlinkCodecTest, TrailingZerosAreTruncatedButOneByteIsKept) {
  CommandAck ack;
  ack.command = 400;
  ack.result = 0;  // everything after the command is zero
  const auto bytes = EncodeMessage(ack, {});
  EXPECT_EQ(bytes[1], 2);  // payload: command (2 bytes); result and extensions truncated
  EXPECT_EQ(bytes.size(), kHeaderLengthV2 + 2 + 2);

  ExtendedSysState all_zero;
  const auto zero_bytes = EncodeMessage(all_zero, {});
  EXPECT_EQ(zero_bytes[1], 1);  // never an empty payload

  FrameParser parser;
  const auto frames = ParseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  const auto decoded = std::get<CommandAck>(*DecodeMessage(frames[0]));
  EXPECT_EQ(decoded.command, 400);
  EXPECT_EQ(decoded.result, 0);
  EXPECT_EQ(decoded.result_param2, 0);
}

TEST(MavlinkCodecTest, V1FramesAreAccepted) {
  Attitude attitude;
  attitude.time_boot_ms = 1234;
  attitude.roll = 0.25f;
  attitude.yawspeed = -1.5f;
  std::array<std::uint8_t, 255> payload{};
  const std::size_t length = SerializePayload(attitude, std::span<std::uint8_t, 255>(payload));
  const auto bytes =
      EncodeFrameV1({9, 1, 1, Attitude::kId}, std::span<const std::uint8_t>(payload.data(), length),
                    Attitude::kCrcExtra);
  ASSERT_EQ(bytes[0], kStartV1);
  FrameParser parser;
  const auto frames = ParseAll(parser, bytes);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].version, 1);
  EXPECT_EQ(frames[0].header.sequence, 9);
  const auto decoded = std::get<Attitude>(*DecodeMessage(frames[0]));
  EXPECT_EQ(decoded.time_boot_ms, 1234u);
  EXPECT_EQ(decoded.roll, 0.25f);
  EXPECT_EQ(decoded.yawspeed, -1.5f);
}

TEST(MavlinkCodecTest, SignedFramesVerifyAndTamperedOrUnsignedOnesAreDropped) {
  SignatureParameters signing;
  for (std::size_t i = 0; i < signing.key.size(); ++i)
    signing.key[i] = static_cast<std::uint8_t>(i * 7 + 1);
  signing.link_id = 3;
  signing.timestamp = 0x0123456789ABull;
  Heartbeat heartbeat;
  heartbeat.custom_mode = 0x00060000;
  const auto bytes = EncodeMessage(heartbeat, {5, 1, 1, 0}, &signing);
  ASSERT_EQ(bytes[2] & kIncompatSigned, kIncompatSigned);
  ASSERT_EQ(bytes.size(), kHeaderLengthV2 + bytes[1] + 2 + kSignatureLength);

  FrameParser verifying(ParserConfig{signing.key, true});
  const auto frames = ParseAll(verifying, bytes);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].is_signed);
  EXPECT_EQ(frames[0].link_id, 3);
  EXPECT_EQ(frames[0].timestamp, 0x0123456789ABull);

  auto tampered = bytes;
  tampered.back() ^= 0x01;  // a signature byte
  EXPECT_TRUE(ParseAll(verifying, tampered).empty());
  EXPECT_EQ(verifying.statistics().signature_errors, 1u);

  SecretKey other_key = signing.key;
  other_key[0] ^= 0xFF;
  FrameParser wrong_key(ParserConfig{other_key, true});
  EXPECT_TRUE(ParseAll(wrong_key, bytes).empty());

  const auto unsigned_bytes = EncodeMessage(heartbeat, {6, 1, 1, 0});
  EXPECT_TRUE(ParseAll(verifying, unsigned_bytes).empty());
  EXPECT_EQ(verifying.statistics().unsigned_rejected, 1u);
  FrameParser lenient(ParserConfig{signing.key, false});
  EXPECT_EQ(ParseAll(lenient, unsigned_bytes).size(), 1u);
}

TEST(MavlinkCodecTest, ParserFindsFramesBehindGarbageAndAcrossSplits) {
  std::vector<std::uint8_t> stream = {0x00, 0xFD, 0x03, 0xFE, 0x55};  // garbage, with start bytes
  Statustext text;
  text.severity = 4;
  std::copy_n("Offboard lost", 13, text.text.begin());
  const auto first = EncodeMessage(text, {1, 1, 1, 0});
  stream.insert(stream.end(), first.begin(), first.end());
  stream.insert(stream.end(), {0xFD, 0xFF, 0x00});  // a truncated, oversized "frame"
  LocalPositionNed position;
  position.x = 1.5f;
  const auto second = EncodeMessage(position, {2, 1, 1, 0});
  stream.insert(stream.end(), second.begin(), second.end());

  for (std::size_t chunk : {std::size_t{1}, std::size_t{3}, std::size_t{7}, stream.size()}) {
    FrameParser parser;
    std::vector<Frame> frames;
    for (std::size_t at = 0; at < stream.size(); at += chunk) {
      const std::size_t n = std::min(chunk, stream.size() - at);
      parser.Feed(std::span<const std::uint8_t>(stream.data() + at, n),
                  [&](const Frame& frame) { frames.push_back(frame); });
    }
    SCOPED_TRACE(chunk);
    // The oversized "frame" swallows the second frame's bytes until the CRC fails; the parser
    // then re-scans and still finds it only if it is complete, so feed enough trailing bytes.
    parser.Feed(std::vector<std::uint8_t>(kMaxFrameLength, 0x00),
                [&](const Frame& frame) { frames.push_back(frame); });
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[0].header.message_id, Statustext::kId);
    EXPECT_EQ(frames[1].header.message_id, LocalPositionNed::kId);
    EXPECT_EQ(std::get<LocalPositionNed>(*DecodeMessage(frames[1])).x, 1.5f);
  }
}

TEST(MavlinkCodecTest, UnknownIncompatibilityFlagsAndUnknownIdsAreDropped) {
  Heartbeat heartbeat;
  auto bytes = EncodeMessage(heartbeat, {});
  bytes[2] = 0x02;  // an incompatibility flag sortie does not know
  FrameParser parser;
  EXPECT_TRUE(ParseAll(parser, bytes).empty());
  EXPECT_EQ(parser.statistics().incompatible, 1u);

  const std::array<std::uint8_t, 3> payload{1, 2, 3};
  const auto unknown = EncodeFrameV2({0, 1, 1, 999}, payload, 0);
  FrameParser second;
  EXPECT_TRUE(ParseAll(second, unknown).empty());
  EXPECT_EQ(second.statistics().unknown_messages, 1u);
}

TEST(MavlinkCodecTest, RandomAndTruncatedFramesNeverCrashHoldBoundedMemoryAndLoseNoGoodFrame) {
  std::mt19937_64 random(1818);
  FrameParser parser;
  std::size_t good_sent = 0;
  std::size_t good_received = 0;
  std::size_t max_buffered = 0;
  for (int round = 0; round < 3000; ++round) {
    std::vector<std::uint8_t> chunk;
    const int kind = static_cast<int>(random() % 4);
    Attitude attitude;
    attitude.time_boot_ms = static_cast<std::uint32_t>(round);
    attitude.roll = static_cast<float>(round) * 0.001f;
    auto frame = EncodeMessage(attitude, {static_cast<std::uint8_t>(round), 1, 1, 0});
    if (kind == 0) {  // random bytes, start bytes likely
      const std::size_t n = random() % 300;
      for (std::size_t i = 0; i < n; ++i) {
        chunk.push_back(random() % 5 == 0 ? 0xFD : static_cast<std::uint8_t>(random()));
      }
    } else if (kind == 1) {  // truncated frame
      frame.resize(random() % frame.size());
      chunk = frame;
    } else if (kind == 2) {  // corrupted frame
      frame[random() % frame.size()] ^= static_cast<std::uint8_t>(1 + random() % 255);
      chunk = frame;
    } else {  // a good frame, after enough filler to flush anything pending
      chunk.assign(kMaxFrameLength, 0x00);
      chunk.insert(chunk.end(), frame.begin(), frame.end());
      ++good_sent;
    }
    parser.Feed(chunk, [&](const Frame& f) {
      if (f.header.message_id == Attitude::kId &&
          f.header.sequence == static_cast<std::uint8_t>(round)) {
        const auto decoded = std::get<Attitude>(*DecodeMessage(f));
        if (decoded.time_boot_ms == static_cast<std::uint32_t>(round)) ++good_received;
      }
    });
    max_buffered = std::max(max_buffered, parser.buffered());
  }
  EXPECT_GT(good_sent, 500u);
  EXPECT_EQ(good_received, good_sent);
  EXPECT_LE(max_buffered, kMaxFrameLength);
  EXPECT_GT(parser.statistics().crc_errors + parser.statistics().unknown_messages, 100u);
}

}  // namespace
}  // namespace sortie::hw::mavlink
