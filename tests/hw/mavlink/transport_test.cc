// The UDP and serial transports' WaitReadable on real descriptors (loopback, a pseudo-terminal):
// a wait ends when bytes arrive, not when its timeout runs out. The waits under test are long
// (kLongWait_s); the test waits for their outcome at most kOutcomeBound, far below, so a wait
// that ignores its descriptor fails the test (after kLongWait_s) instead of passing it late.
// Bytes are sent once the waiting thread is blocked in poll(2), read from /proc, so they
// arrive during the wait and not before it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "hw/mavlink/transport.h"

namespace sortie::hw::mavlink {
namespace {

namespace asio = boost::asio;

constexpr double kLongWait_s = 60.0;
constexpr auto kOutcomeBound = std::chrono::seconds(10);

std::unique_ptr<Transport> OpenEndpoint(const std::string& endpoint) {
  std::string error;
  const auto address = ParseEndpoint(endpoint, &error);
  EXPECT_TRUE(address.has_value()) << error;
  if (!address) return nullptr;
  auto transport = OpenTransport(*address, &error);
  EXPECT_NE(transport, nullptr) << error;
  return transport;
}

// Sends `bytes` as one datagram from an ephemeral port to 127.0.0.1:port.
void SendDatagram(std::uint16_t port, const std::vector<std::uint8_t>& bytes) {
  asio::io_context io;
  asio::ip::udp::socket socket(io, asio::ip::udp::endpoint(asio::ip::udp::v4(), 0));
  socket.send_to(asio::buffer(bytes),
                 asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), port));
}

std::vector<std::uint8_t> ReceiveAll(Transport& transport) {
  std::array<std::uint8_t, 256> buffer{};
  const std::size_t n = transport.Receive(buffer);
  return {buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n)};
}

// True while thread `tid` of this process is inside poll(2) or ppoll(2).
bool BlockedInPoll(pid_t tid) {
  std::ifstream syscall_file("/proc/self/task/" + std::to_string(tid) + "/syscall");
  long number = -1;
  syscall_file >> number;
#ifdef SYS_poll
  if (number == SYS_poll) return true;
#endif
  return number == SYS_ppoll;
}

// Runs transport.WaitReadable(kLongWait_s) on its own thread, calls `send` once that thread is
// blocked in poll(2), and expects the wait to end within kOutcomeBound with true and the bytes
// `expected` to be received.
void ExpectWaitEndsOnArrival(Transport& transport, const std::function<void()>& send,
                             const std::vector<std::uint8_t>& expected) {
  std::atomic<pid_t> waiter{0};
  auto waited = std::async(std::launch::async, [&] {
    waiter = gettid();
    return transport.WaitReadable(kLongWait_s);
  });
  const auto give_up = std::chrono::steady_clock::now() + kOutcomeBound;
  while (!(waiter != 0 && BlockedInPoll(waiter)) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::yield();
  }
  ASSERT_TRUE(BlockedInPoll(waiter)) << "the waiting thread never blocked in poll";
  send();
  ASSERT_EQ(waited.wait_for(kOutcomeBound), std::future_status::ready)
      << "WaitReadable(" << kLongWait_s << ") did not end when bytes arrived";
  EXPECT_TRUE(waited.get());
  EXPECT_EQ(ReceiveAll(transport), expected);
}

TEST(MavlinkTransportTest, AQueuedDatagramEndsALongUdpWaitWithTrue) {
  auto transport = OpenEndpoint("udp://127.0.0.1:0");
  ASSERT_NE(transport, nullptr);
  const std::vector<std::uint8_t> datagram = {0xFD, 1, 2, 3};
  SendDatagram(transport->LocalPort(), datagram);

  auto waited =
      std::async(std::launch::async, [&] { return transport->WaitReadable(kLongWait_s); });
  ASSERT_EQ(waited.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  EXPECT_TRUE(waited.get());
  EXPECT_EQ(ReceiveAll(*transport), datagram);
}

TEST(MavlinkTransportTest, ADatagramArrivingDuringALongUdpWaitEndsIt) {
  auto transport = OpenEndpoint("udp://127.0.0.1:0");
  ASSERT_NE(transport, nullptr);
  const std::vector<std::uint8_t> datagram = {0xFD, 4, 5, 6};
  ExpectWaitEndsOnArrival(
      *transport, [&] { SendDatagram(transport->LocalPort(), datagram); }, datagram);
}

TEST(MavlinkTransportTest, AReplyArrivingDuringALongUdpoutWaitEndsIt) {
  // udpout: the transport sends first, the peer answers to the transport's ephemeral port.
  asio::io_context io;
  asio::ip::udp::socket peer(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  auto transport =
      OpenEndpoint("udpout://127.0.0.1:" + std::to_string(peer.local_endpoint().port()));
  ASSERT_NE(transport, nullptr);
  const std::vector<std::uint8_t> hello = {0xFD, 0};
  ASSERT_TRUE(transport->Send(hello));
  std::array<std::uint8_t, 16> buffer{};
  asio::ip::udp::endpoint sender;
  ASSERT_EQ(peer.receive_from(asio::buffer(buffer), sender), hello.size());
  const std::vector<std::uint8_t> reply = {0xFD, 7, 8};
  ExpectWaitEndsOnArrival(
      *transport, [&] { peer.send_to(asio::buffer(reply), sender); }, reply);
}

TEST(MavlinkTransportTest, BytesArrivingDuringALongSerialWaitEndIt) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  auto transport = OpenEndpoint("serial://" + std::string(ptsname(master)) + ":115200");
  ASSERT_NE(transport, nullptr);
  const std::vector<std::uint8_t> bytes = {0xFD, 9, 10, 11, 12};
  ExpectWaitEndsOnArrival(
      *transport,
      [&] {
        ASSERT_EQ(write(master, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
      },
      bytes);
  transport.reset();
  close(master);
}

}  // namespace
}  // namespace sortie::hw::mavlink
