// The serial transport on a real pseudo-terminal: the driver opens the pty's slave as
// serial:///dev/pts/N:BAUD, the test plays the vehicle on the master side with the codec.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include "hw/mavlink/mavlink_autopilot.h"

namespace sortie::hw::mavlink {
namespace {

class PseudoTerminal {
 public:
  PseudoTerminal() {
    master_ = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (master_ >= 0 && grantpt(master_) == 0 && unlockpt(master_) == 0) {
      slave_name_ = ptsname(master_);
    }
  }
  ~PseudoTerminal() {
    if (master_ >= 0) close(master_);
  }
  bool ok() const { return !slave_name_.empty(); }
  const std::string& slave() const { return slave_name_; }
  void Write(const std::vector<std::uint8_t>& bytes) {
    ASSERT_EQ(write(master_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  std::vector<std::uint8_t> Read() {
    std::vector<std::uint8_t> bytes(4096);
    const ssize_t n = read(master_, bytes.data(), bytes.size());
    bytes.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return bytes;
  }

 private:
  int master_ = -1;
  std::string slave_name_;
};

TEST(MavlinkSerialTest, DriverHeartbeatsAndTelemetryCrossAPseudoTerminal) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  std::string error;
  const auto address = ParseEndpoint("mavlink:serial://" + pty.slave() + ":921600", &error);
  ASSERT_TRUE(address.has_value()) << error;
  auto transport = OpenTransport(*address, &error);
  ASSERT_NE(transport, nullptr) << error;
  ManualClock clock;
  MavlinkAutopilot driver(std::move(transport), clock, MavlinkAutopilotConfig{});

  Heartbeat heartbeat;
  heartbeat.type = kTypeQuadrotor;
  heartbeat.autopilot = kAutopilotPx4;
  LocalPositionNed position;
  position.x = 2.0f;
  position.y = -1.0f;
  position.z = -0.5f;
  std::vector<std::uint8_t> stream = EncodeMessage(heartbeat, {0, 1, 1, 0});
  const auto second = EncodeMessage(position, {1, 1, 1, 0});
  stream.insert(stream.end(), second.begin(), second.end());
  pty.Write(stream);

  FrameParser parser;
  int driver_heartbeats = 0;
  for (int i = 0; i < 200 && !(driver.Status().ok() && driver_heartbeats > 0); ++i) {
    driver.link().WaitReadable(0.01);
    clock.Advance(0.01);
    driver.Poll();
    parser.Feed(pty.Read(), [&](const Frame& frame) {
      if (frame.header.message_id == Heartbeat::kId) ++driver_heartbeats;
    });
  }
  EXPECT_TRUE(driver.Status().ok()) << driver.Status().reason;
  EXPECT_GT(driver_heartbeats, 0);
  EXPECT_NEAR(driver.State().vehicle.position.x(), 2.0, 1e-6);
  EXPECT_NEAR(driver.State().vehicle.position.y(), 1.0, 1e-6);  // NED east -1 is sortie y +1
  EXPECT_NEAR(driver.State().vehicle.position.z(), 0.5, 1e-6);
}

}  // namespace
}  // namespace sortie::hw::mavlink
