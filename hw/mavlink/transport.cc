#include "hw/mavlink/transport.h"

#include <algorithm>
#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/write.hpp>
#include <charconv>
#include <chrono>
#include <cmath>
#include <deque>
#include <mutex>
#include <utility>
#include <vector>

#include <poll.h>

namespace sortie::hw::mavlink {
namespace asio = boost::asio;

namespace {

bool ParseNumber(std::string_view text, unsigned long max, unsigned long* value) {
  if (text.empty()) return false;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *value);
  return result.ec == std::errc() && result.ptr == text.data() + text.size() && *value <= max;
}

// Waits at most timeout_s for `fd` to become readable, touching no Asio object (so another
// thread may send on the same socket meanwhile).
void WaitFd(int fd, double timeout_s) {
  pollfd entry{fd, POLLIN, 0};
  const int ms = static_cast<int>(std::ceil(std::max(0.0, timeout_s) * 1000.0));
  ::poll(&entry, 1, ms);
}

// Received bytes waiting for Receive(), bounded.
class ByteQueue {
 public:
  void Push(std::span<const std::uint8_t> bytes) {
    bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
    if (bytes_.size() > Transport::kMaxQueuedBytes) {
      bytes_.erase(
          bytes_.begin(),
          bytes_.begin() + static_cast<std::ptrdiff_t>(bytes_.size() - Transport::kMaxQueuedBytes));
    }
  }
  std::size_t Pop(std::span<std::uint8_t> out) {
    const std::size_t n = std::min(out.size(), bytes_.size());
    std::copy_n(bytes_.begin(), n, out.begin());
    bytes_.erase(bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(n));
    return n;
  }
  bool empty() const { return bytes_.empty(); }

 private:
  std::deque<std::uint8_t> bytes_;
};

// What the UDP and serial transports share: the io_context their receive handlers run on, the
// queue those handlers fill, and the mutex that guards both and every Asio object of the derived
// transport (Send may come from another thread, the setpoint sender of
// hw/mavlink/mavlink_autopilot.h, than Receive and WaitReadable). A derived transport locks
// mutex_ in each of its own calls and builds its socket or port on io_; its receive handlers run
// only inside Receive and WaitReadable, with mutex_ held.
class QueuedTransport : public Transport {
 public:
  // False when the derived constructor could not open its socket or port (it said why).
  bool ok() const { return ok_; }
  std::size_t Receive(std::span<std::uint8_t> out) final {
    const std::lock_guard lock(mutex_);
    RunReadyHandlers();
    return queue_.Pop(out);
  }
  bool WaitReadable(double timeout_s) final {
    if (Drain() || timeout_s <= 0.0) return !Empty();
    WaitFd(fd_, timeout_s);
    Drain();
    return !Empty();
  }

 protected:
  mutable std::mutex mutex_;
  asio::io_context io_;
  ByteQueue queue_;
  // The descriptor WaitReadable polls: the derived transport's socket or port, set once it is
  // open (-1 before, which poll() ignores).
  int fd_ = -1;

  // For a derived constructor that could not open: *error = why, and ok() is false.
  void Fail(std::string* error, std::string why) {
    *error = std::move(why);
    ok_ = false;
  }

 private:
  void RunReadyHandlers() {  // with mutex_ held
    io_.poll();
    io_.restart();
  }
  // Runs the ready receive handlers; true when bytes are queued.
  bool Drain() {
    const std::lock_guard lock(mutex_);
    RunReadyHandlers();
    return !queue_.empty();
  }
  bool Empty() const {
    const std::lock_guard lock(mutex_);
    return queue_.empty();
  }

  bool ok_ = true;
};

class UdpTransport final : public QueuedTransport {
 public:
  UdpTransport(asio::ip::udp::endpoint local, std::optional<asio::ip::udp::endpoint> remote,
               std::string* error)
      : socket_(io_), remote_(remote) {
    boost::system::error_code ec;
    socket_.open(local.protocol(), ec);
    if (!ec) socket_.set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) socket_.bind(local, ec);
    if (ec) {
      Fail(error, "cannot bind udp " + local.address().to_string() + ":" +
                      std::to_string(local.port()) + ": " + ec.message());
      return;
    }
    fd_ = socket_.native_handle();
    Arm();
  }
  bool Send(std::span<const std::uint8_t> bytes) override {
    const std::lock_guard lock(mutex_);
    if (!remote_) return false;
    boost::system::error_code ec;
    socket_.send_to(asio::buffer(bytes.data(), bytes.size()), *remote_, 0, ec);
    return !ec;
  }
  std::string Describe() const override {
    const std::lock_guard lock(mutex_);
    boost::system::error_code ec;
    const auto local = socket_.local_endpoint(ec);
    std::string text = "udp " + local.address().to_string() + ":" + std::to_string(local.port());
    if (remote_) {
      text +=
          " (peer " + remote_->address().to_string() + ":" + std::to_string(remote_->port()) + ")";
    }
    return text;
  }
  std::uint16_t LocalPort() const override {
    const std::lock_guard lock(mutex_);
    boost::system::error_code ec;
    return socket_.local_endpoint(ec).port();
  }

 private:
  void Arm() {
    socket_.async_receive_from(asio::buffer(datagram_), sender_,
                               [this](const boost::system::error_code& ec, std::size_t n) {
                                 if (ec == asio::error::operation_aborted) return;
                                 if (!ec) {
                                   queue_.Push(std::span<const std::uint8_t>(datagram_.data(), n));
                                   if (!fixed_remote_) remote_ = sender_;
                                 }
                                 Arm();
                               });
  }

  asio::ip::udp::socket socket_;
  std::optional<asio::ip::udp::endpoint> remote_;
  bool fixed_remote_ = remote_.has_value();
  asio::ip::udp::endpoint sender_;
  std::array<std::uint8_t, 2048> datagram_{};
};

class SerialTransport final : public QueuedTransport {
 public:
  SerialTransport(const std::string& device, unsigned baud, std::string* error)
      : port_(io_), device_(device) {
    boost::system::error_code ec;
    port_.open(device, ec);
    if (!ec) port_.set_option(asio::serial_port_base::baud_rate(baud), ec);
    if (!ec) port_.set_option(asio::serial_port_base::character_size(8), ec);
    if (!ec) {
      port_.set_option(
          asio::serial_port_base::flow_control(asio::serial_port_base::flow_control::none), ec);
    }
    if (ec) {
      Fail(error, "cannot open serial " + device + ": " + ec.message());
      return;
    }
    fd_ = port_.native_handle();
    Arm();
  }
  bool Send(std::span<const std::uint8_t> bytes) override {
    const std::lock_guard lock(mutex_);
    boost::system::error_code ec;
    asio::write(port_, asio::buffer(bytes.data(), bytes.size()), ec);
    return !ec;
  }
  std::string Describe() const override { return "serial " + device_; }
  std::uint16_t LocalPort() const override { return 0; }

 private:
  void Arm() {
    port_.async_read_some(asio::buffer(chunk_),
                          [this](const boost::system::error_code& ec, std::size_t n) {
                            if (ec) return;  // device gone: the heartbeat watch reports it
                            queue_.Push(std::span<const std::uint8_t>(chunk_.data(), n));
                            Arm();
                          });
  }

  asio::serial_port port_;
  std::string device_;
  std::array<std::uint8_t, 512> chunk_{};
};

}  // namespace

std::optional<EndpointAddress> ParseEndpoint(std::string_view text, std::string* error) {
  const std::string original(text);
  if (text.substr(0, 8) == "mavlink:") text.remove_prefix(8);
  EndpointAddress address;
  auto fail = [&](const std::string& why) {
    *error = "endpoint '" + original + "': " + why +
             " (expected udp://HOST:PORT, udpout://HOST:PORT or serial:///dev/DEVICE:BAUD)";
    return std::nullopt;
  };
  std::string_view rest;
  if (text.substr(0, 6) == "udp://") {
    address.kind = EndpointAddress::Kind::kUdpListen;
    rest = text.substr(6);
  } else if (text.substr(0, 9) == "udpout://") {
    address.kind = EndpointAddress::Kind::kUdpConnect;
    rest = text.substr(9);
  } else if (text.substr(0, 9) == "serial://") {
    address.kind = EndpointAddress::Kind::kSerial;
    rest = text.substr(9);
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string_view::npos || rest.empty() || rest[0] != '/') {
      return fail("a serial endpoint needs an absolute device path and a baud rate");
    }
    unsigned long baud = 0;
    if (!ParseNumber(rest.substr(colon + 1), 4000000, &baud) || baud == 0) {
      return fail("baud rate '" + std::string(rest.substr(colon + 1)) + "' is not a number");
    }
    address.device = std::string(rest.substr(0, colon));
    address.baud = static_cast<unsigned>(baud);
    return address;
  } else {
    return fail("unknown scheme");
  }
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string_view::npos) return fail("missing ':PORT'");
  unsigned long port = 0;
  if (!ParseNumber(rest.substr(colon + 1), 65535, &port)) {
    return fail("port '" + std::string(rest.substr(colon + 1)) + "' is not a number 0-65535");
  }
  std::string host(rest.substr(0, colon));
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  boost::system::error_code ec;
  asio::ip::make_address(host, ec);
  if (ec) return fail("host '" + host + "' is not an IP address");
  if (address.kind == EndpointAddress::Kind::kUdpConnect && port == 0) {
    return fail("udpout needs a non-zero port");
  }
  address.host = host;
  address.port = static_cast<std::uint16_t>(port);
  return address;
}

std::unique_ptr<Transport> OpenTransport(const EndpointAddress& address, std::string* error) {
  if (address.kind == EndpointAddress::Kind::kSerial) {
    auto serial = std::make_unique<SerialTransport>(address.device, address.baud, error);
    if (!serial->ok()) return nullptr;
    return serial;
  }
  boost::system::error_code ec;
  const asio::ip::address ip = asio::ip::make_address(address.host, ec);
  if (ec) {
    *error = "host '" + address.host + "' is not an IP address";
    return nullptr;
  }
  std::unique_ptr<UdpTransport> udp;
  if (address.kind == EndpointAddress::Kind::kUdpListen) {
    udp = std::make_unique<UdpTransport>(asio::ip::udp::endpoint(ip, address.port), std::nullopt,
                                         error);
  } else {
    const asio::ip::udp::endpoint remote(ip, address.port);
    const asio::ip::udp::endpoint local(ip.is_v4() ? asio::ip::address(asio::ip::address_v4::any())
                                                   : asio::ip::address(asio::ip::address_v6::any()),
                                        0);
    udp = std::make_unique<UdpTransport>(local, remote, error);
  }
  if (!udp->ok()) return nullptr;
  return udp;
}

}  // namespace sortie::hw::mavlink
