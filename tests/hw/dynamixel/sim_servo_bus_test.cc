// The simulated servo bus at the byte level, without the driver: raw instruction packets written
// to the pty's slave side, status packets read back with a bounded poll.
#include "hw/dynamixel/sim_servo_bus.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include "hw/dynamixel/control_table.h"

namespace sortie::hw::dynamixel {
namespace {

class RawPort {
 public:
  explicit RawPort(const std::string& path) : fd_(::open(path.c_str(), O_RDWR | O_NOCTTY)) {
    termios raw{};
    ::tcgetattr(fd_, &raw);
    ::cfmakeraw(&raw);
    ::tcsetattr(fd_, TCSANOW, &raw);
  }
  ~RawPort() { ::close(fd_); }
  bool ok() const { return fd_ >= 0; }
  void Write(const Bytes& bytes) {
    ASSERT_EQ(::write(fd_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  // The next packet, waiting at most 2 s in total; kNone when nothing complete arrived.
  PacketReceiver::Result Read() {
    for (int attempt = 0; attempt < 20; ++attempt) {
      PacketReceiver::Result next = receiver_.Next();
      if (next.event != PacketReceiver::Event::kNone) return next;
      pollfd fds{fd_, POLLIN, 0};
      if (::poll(&fds, 1, 100) <= 0) continue;
      std::uint8_t buffer[256];
      const ssize_t count = ::read(fd_, buffer, sizeof(buffer));
      if (count > 0)
        receiver_.Feed(std::span<const std::uint8_t>(buffer, static_cast<std::size_t>(count)));
    }
    return {};
  }

 private:
  int fd_;
  PacketReceiver receiver_;
};

TEST(SimServoBusTest, AnswersPingWithModelAndFirmwareAndABadCrcWithTheCrcErrorNumber) {
  SimServoBus bus;
  bus.AddServo({1, xseries::kXm430W350ModelNumber, 2048, 45});
  bus.Start();
  RawPort port(bus.slave_path());
  ASSERT_TRUE(port.ok());

  port.Write(EncodeInstruction(1, Instruction::kPing, {}));
  PacketReceiver::Result reply = port.Read();
  ASSERT_EQ(reply.event, PacketReceiver::Event::kPacket);
  EXPECT_EQ(reply.packet.parameters, (Bytes{0xFC, 0x03, 45}));  // 1020 = 0x03FC, firmware 45

  Bytes corrupted = EncodeInstruction(1, Instruction::kRead, ReadParameters(132, 4));
  corrupted.back() ^= 0x40;
  port.Write(corrupted);
  reply = port.Read();
  ASSERT_EQ(reply.event, PacketReceiver::Event::kPacket);
  EXPECT_EQ(reply.packet.status_error(), StatusError::kCrcError);
  EXPECT_TRUE(reply.packet.parameters.empty());

  port.Write(EncodeInstruction(1, static_cast<Instruction>(0x42), {}));  // no such instruction
  reply = port.Read();
  ASSERT_EQ(reply.event, PacketReceiver::Event::kPacket);
  EXPECT_EQ(reply.packet.status_error(), StatusError::kInstructionError);

  bus.InjectHardwareError(1, xseries::kElectricalShockErrorBit);
  port.Write(EncodeInstruction(1, Instruction::kPing, {}));
  reply = port.Read();
  ASSERT_EQ(reply.event, PacketReceiver::Event::kPacket);
  EXPECT_TRUE(reply.packet.alert());
  port.Write(EncodeInstruction(1, Instruction::kReboot, {}));
  ASSERT_EQ(port.Read().event, PacketReceiver::Event::kPacket);
  EXPECT_EQ(bus.Register(1, xseries::kHardwareErrorStatus.address, 1), 0u);
  EXPECT_EQ(bus.InstructionCount(Instruction::kPing), 2u);
}

TEST(SimServoBusTest, BroadcastPingIsAnsweredByEveryServoInIdOrder) {
  SimServoBus bus;
  bus.AddServo({2, xseries::kXm430W350ModelNumber, 2048});
  bus.AddServo({1, xseries::kXm430W350ModelNumber, 2048});
  bus.Start();
  RawPort port(bus.slave_path());
  port.Write(EncodeInstruction(kBroadcastId, Instruction::kPing, {}));
  EXPECT_EQ(port.Read().packet.id, 1);
  EXPECT_EQ(port.Read().packet.id, 2);
}

}  // namespace
}  // namespace sortie::hw::dynamixel
