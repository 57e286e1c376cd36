// Packet encoding against the worked examples of the ROBOTIS Protocol 2.0 specification
// (e-Manual "Protocol 2.0", Instruction Details): the exact bytes, CRCs included.
#include "hw/dynamixel/protocol.h"

#include <gtest/gtest.h>

#include <random>

#include "hw/dynamixel/control_table.h"

namespace sortie::hw::dynamixel {
namespace {

Bytes Concat(const Bytes& a, const Bytes& b) {
  Bytes out = a;
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

Packet ReceiveOne(const Bytes& bytes) {
  PacketReceiver receiver;
  receiver.Feed(bytes);
  const PacketReceiver::Result result = receiver.Next();
  EXPECT_EQ(result.event, PacketReceiver::Event::kPacket);
  return result.packet;
}

TEST(DynamixelProtocolTest, PingExampleMatchesTheSpecification) {
  EXPECT_EQ(EncodeInstruction(1, Instruction::kPing, {}),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01, 0x19, 0x4E}));
  EXPECT_EQ(EncodeInstruction(kBroadcastId, Instruction::kPing, {}),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x03, 0x00, 0x01, 0x31, 0x42}));
  // The status packets of ID 1 and ID 2 (XM430-W210, model 1030, firmware 38).
  EXPECT_EQ(
      EncodeStatus(1, 0, Bytes{0x06, 0x04, 0x26}),
      (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00, 0x55, 0x00, 0x06, 0x04, 0x26, 0x65, 0x5D}));
  EXPECT_EQ(
      EncodeStatus(2, 0, Bytes{0x06, 0x04, 0x26}),
      (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x02, 0x07, 0x00, 0x55, 0x00, 0x06, 0x04, 0x26, 0x6F, 0x6D}));
}

TEST(DynamixelProtocolTest, ReadExampleMatchesTheSpecification) {
  EXPECT_EQ(
      EncodeInstruction(1, Instruction::kRead,
                        ReadParameters(xseries::kPresentPosition.address, 4)),
      (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00, 0x02, 0x84, 0x00, 0x04, 0x00, 0x1D, 0x15}));
  const Bytes status = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x08, 0x00, 0x55,
                        0x00, 0xA6, 0x00, 0x00, 0x00, 0x8C, 0xC0};
  EXPECT_EQ(EncodeStatus(1, 0, LittleEndian(166, 4)), status);
  const Packet packet = ReceiveOne(status);
  EXPECT_TRUE(packet.is_status());
  EXPECT_EQ(packet.id, 1);
  EXPECT_FALSE(packet.alert());
  EXPECT_EQ(FromLittleEndian(packet.parameters), 166u);
}

TEST(DynamixelProtocolTest, WriteExampleMatchesTheSpecification) {
  EXPECT_EQ(
      EncodeInstruction(1, Instruction::kWrite,
                        WriteParameters(xseries::kGoalPosition.address, LittleEndian(512, 4))),
      (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x09, 0x00, 0x03, 0x74, 0x00, 0x00, 0x02, 0x00, 0x00,
             0xCA, 0x89}));
  EXPECT_EQ(EncodeStatus(1, 0, {}),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x04, 0x00, 0x55, 0x00, 0xA1, 0x0C}));
}

TEST(DynamixelProtocolTest, SyncReadExampleMatchesTheSpecification) {
  const Bytes ids = {1, 2};
  EXPECT_EQ(EncodeInstruction(kBroadcastId, Instruction::kSyncRead,
                              SyncReadParameters(xseries::kPresentPosition.address, 4, ids)),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x84, 0x00, 0x04, 0x00, 0x01,
                   0x02, 0xCE, 0xFA}));
  // ID 2 answers 2079 (0x081F).
  EXPECT_EQ(EncodeStatus(2, 0, LittleEndian(2079, 4)),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x02, 0x08, 0x00, 0x55, 0x00, 0x1F, 0x08, 0x00, 0x00,
                   0xBA, 0xBE}));
}

TEST(DynamixelProtocolTest, SyncWriteExampleMatchesTheSpecification) {
  const std::vector<SyncWriteItem> items = {{1, LittleEndian(150, 4)}, {2, LittleEndian(170, 4)}};
  EXPECT_EQ(EncodeInstruction(kBroadcastId, Instruction::kSyncWrite,
                              SyncWriteParameters(xseries::kGoalPosition.address, 4, items)),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x11, 0x00, 0x83, 0x74, 0x00, 0x04, 0x00,
                   0x01, 0x96, 0x00, 0x00, 0x00, 0x02, 0xAA, 0x00, 0x00, 0x00, 0x82, 0x87}));
}

TEST(DynamixelProtocolTest, OtherInstructionExamplesMatchTheSpecification) {
  // Reg Write of Goal Velocity 200, Action, Reboot, Factory Reset (except ID), Clear.
  EXPECT_EQ(
      EncodeInstruction(1, Instruction::kRegWrite,
                        WriteParameters(xseries::kGoalVelocity.address, LittleEndian(200, 4))),
      (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x09, 0x00, 0x04, 0x68, 0x00, 0xC8, 0x00, 0x00, 0x00,
             0xAE, 0x8E}));
  EXPECT_EQ(EncodeInstruction(1, Instruction::kAction, {}),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x05, 0x02, 0xCE}));
  EXPECT_EQ(EncodeInstruction(1, Instruction::kReboot, {}),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x08, 0x2F, 0x4E}));
  EXPECT_EQ(EncodeInstruction(1, Instruction::kFactoryReset, Bytes{0x01}),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x04, 0x00, 0x06, 0x01, 0xA1, 0xE6}));
  EXPECT_EQ(EncodeInstruction(1, Instruction::kClear, Bytes{0x01, 0x44, 0x58, 0x4C, 0x22}),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x08, 0x00, 0x10, 0x01, 0x44, 0x58, 0x4C, 0x22,
                   0xB1, 0xDC}));
  // Bulk Read status packets: Present Voltage 119 from ID 1, Present Temperature 36 from ID 2.
  EXPECT_EQ(EncodeStatus(1, 0, LittleEndian(119, 2)),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x06, 0x00, 0x55, 0x00, 0x77, 0x00, 0xC3, 0x69}));
  EXPECT_EQ(EncodeStatus(2, 0, LittleEndian(36, 1)),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x02, 0x05, 0x00, 0x55, 0x00, 0x24, 0x8B, 0xA9}));
}

TEST(DynamixelProtocolTest, StuffingAddsFdAfterEveryHeaderPatternAndCountsItInTheLength) {
  EXPECT_EQ(Stuff(Bytes{0x03, 0xFF, 0xFF, 0xFD, 0x01}),
            (Bytes{0x03, 0xFF, 0xFF, 0xFD, 0xFD, 0x01}));
  EXPECT_EQ(Unstuff(Bytes{0x03, 0xFF, 0xFF, 0xFD, 0xFD, 0x01}),
            (Bytes{0x03, 0xFF, 0xFF, 0xFD, 0x01}));
  // An already stuffed-looking sequence gets one more FD and comes back unchanged.
  const Bytes tricky = {0xFF, 0xFF, 0xFD, 0xFD, 0xFF, 0xFF, 0xFD};
  EXPECT_EQ(Stuff(tricky), (Bytes{0xFF, 0xFF, 0xFD, 0xFD, 0xFD, 0xFF, 0xFF, 0xFD, 0xFD}));
  EXPECT_EQ(Unstuff(Stuff(tricky)), tricky);
  // WRITE of FF FF FD 00 at address 0x0074: INST + 6 parameters + 1 stuffing byte + 2 CRC.
  const Bytes data = {0xFF, 0xFF, 0xFD, 0x00};
  const Bytes packet = EncodeInstruction(1, Instruction::kWrite, WriteParameters(0x74, data));
  EXPECT_EQ(packet[5], 10);
  EXPECT_EQ(packet.size(), 7u + 10u);
  const Packet decoded = ReceiveOne(packet);
  EXPECT_EQ(decoded.instruction, static_cast<std::uint8_t>(Instruction::kWrite));
  EXPECT_EQ(decoded.parameters, WriteParameters(0x74, data));
}

TEST(DynamixelProtocolTest, ReceiverSkipsNoiseFindsSplitPacketsAndRejectsABadCrc) {
  const Bytes ping_status = EncodeStatus(1, 0, Bytes{0x06, 0x04, 0x26});
  PacketReceiver receiver;
  Bytes stream = Concat(Bytes{0x00, 0xFF, 0x12, 0xFF, 0xFF}, ping_status);
  // Fed one byte at a time: nothing until the last CRC byte.
  for (std::size_t i = 0; i + 1 < stream.size(); ++i) {
    receiver.Feed(std::span(stream).subspan(i, 1));
    ASSERT_EQ(receiver.Next().event, PacketReceiver::Event::kNone) << "byte " << i;
  }
  receiver.Feed(std::span(stream).last(1));
  const PacketReceiver::Result result = receiver.Next();
  ASSERT_EQ(result.event, PacketReceiver::Event::kPacket);
  EXPECT_EQ(result.packet.parameters, (Bytes{0x06, 0x04, 0x26}));

  Bytes corrupted = ping_status;
  corrupted[corrupted.size() - 1] ^= 0x01;
  receiver.Feed(Concat(corrupted, ping_status));
  const PacketReceiver::Result bad = receiver.Next();
  EXPECT_EQ(bad.event, PacketReceiver::Event::kCrcMismatch);
  EXPECT_EQ(bad.packet.id, 1);
  EXPECT_EQ(receiver.Next().event, PacketReceiver::Event::kPacket);  // the next one is intact
}

TEST(DynamixelProtocolTest, AlertBitAndErrorNumberAreDecodedFromTheStatusErrorByte) {
  const Packet packet = ReceiveOne(
      EncodeStatus(2, kAlertBit | static_cast<std::uint8_t>(StatusError::kDataLimitError), {}));
  EXPECT_TRUE(packet.alert());
  EXPECT_EQ(packet.status_error(), StatusError::kDataLimitError);
}

TEST(DynamixelProtocolTest, AnOversizedLengthIsAFramingErrorNotAnAllocation) {
  PacketReceiver receiver;
  receiver.Feed(Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0xFF, 0xFF, 0x55});
  EXPECT_EQ(receiver.Next().event, PacketReceiver::Event::kMalformed);
  EXPECT_EQ(receiver.Next().event, PacketReceiver::Event::kNone);
  EXPECT_LT(receiver.buffered(), 8u);
}

TEST(DynamixelProtocolTest, RandomBytesNeverOverflowTheReceiverAndAPacketAfterThemIsFound) {
  std::mt19937 random(19);  // seeded: the same bytes every run
  std::uniform_int_distribution<int> byte(0, 255);
  PacketReceiver receiver;
  int events = 0;
  for (int chunk = 0; chunk < 2000; ++chunk) {
    Bytes noise(64);
    for (std::uint8_t& b : noise) b = static_cast<std::uint8_t>(byte(random));
    if (chunk % 7 == 0) noise.insert(noise.begin(), {0xFF, 0xFF, 0xFD, 0x00});  // false headers
    receiver.Feed(noise);
    while (receiver.Next().event != PacketReceiver::Event::kNone) ++events;
    ASSERT_LE(receiver.buffered(), PacketReceiver::kMaxPacketLength + 7 + 64 + 4);
  }
  receiver.Clear();
  receiver.Feed(Concat(Bytes{0x12, 0xFF}, EncodeStatus(4, 0, Bytes{0x01})));
  const PacketReceiver::Result result = receiver.Next();
  ASSERT_EQ(result.event, PacketReceiver::Event::kPacket);
  EXPECT_EQ(result.packet.id, 4);
  EXPECT_GT(events, 0);  // the false headers were reported as framing or CRC errors
}

}  // namespace
}  // namespace sortie::hw::dynamixel
