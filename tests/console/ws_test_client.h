// A Foxglove WebSocket client for the console's C++ tests and load program: Boost.Beast on its own
// thread, frames collected in a queue that the test waits on with a bounded wait. A "stalled"
// client completes the handshake and then never reads, like a viewer whose machine froze.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/console/foxglove_protocol.h"

namespace sortie::console::testing {

struct ReceivedFrame {
  bool binary = false;
  std::string data;
  std::chrono::steady_clock::time_point received;
};

class TestClient {
 public:
  enum class Mode { kReading, kStalled };

  // Connects to 127.0.0.1:`port` offering foxglove.websocket.v1; throws on failure.
  explicit TestClient(std::uint16_t port, Mode mode = Mode::kReading,
                      std::string subprotocol = std::string(kSubprotocol))
      : ws_(io_) {
    namespace beast = boost::beast;
    boost::asio::ip::tcp::resolver resolver(io_);
    auto endpoints = resolver.resolve("127.0.0.1", std::to_string(port));
    beast::get_lowest_layer(ws_).connect(endpoints);
    if (mode == Mode::kStalled) {
      // A tiny receive window, so the server's socket buffer fills quickly.
      beast::get_lowest_layer(ws_).socket().set_option(
          boost::asio::socket_base::receive_buffer_size(4096));
    }
    ws_.set_option(beast::websocket::stream_base::decorator(
        [subprotocol](beast::websocket::request_type& request) {
          request.set(beast::http::field::sec_websocket_protocol, subprotocol);
        }));
    ws_.handshake("127.0.0.1:" + std::to_string(port), "/");
    if (mode == Mode::kReading) {
      ReadNext();
      thread_ = std::thread([this] { io_.run(); });
    }
  }

  ~TestClient() {
    if (thread_.joinable()) {
      boost::asio::post(io_, [this] {
        boost::beast::error_code ignored;
        boost::beast::get_lowest_layer(ws_).socket().close(ignored);
      });
      thread_.join();
    }
  }

  // The next frame, waiting at most `timeout`; nullopt on timeout or when the server closed.
  std::optional<ReceivedFrame> Next(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!ready_.wait_for(lock, timeout, [this] { return !frames_.empty() || closed_; })) {
      return std::nullopt;
    }
    if (frames_.empty()) return std::nullopt;
    ReceivedFrame frame = std::move(frames_.front());
    frames_.pop_front();
    return frame;
  }

  // The first frame for which `accept` is true, waiting at most `timeout` (nullopt then). Frames
  // it skips are kept, in order, for later calls.
  std::optional<ReceivedFrame> NextWhere(const std::function<bool(const ReceivedFrame&)>& accept,
                                         std::chrono::milliseconds timeout) {
    for (auto it = skipped_.begin(); it != skipped_.end(); ++it) {
      if (accept(*it)) {
        ReceivedFrame frame = std::move(*it);
        skipped_.erase(it);
        return frame;
      }
    }
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      std::optional<ReceivedFrame> frame = Next(left);
      if (!frame) return std::nullopt;
      if (accept(*frame)) return frame;
      skipped_.push_back(std::move(*frame));
    }
  }

  // Sends from the client's thread (or directly, for a stalled client that has none).
  void SendText(const std::string& text) { Send(text, false); }
  void SendBinary(const std::string& data) { Send(data, true); }

  bool closed() {
    std::lock_guard lock(mutex_);
    return closed_;
  }

 private:
  void Send(const std::string& data, bool binary) {
    if (!thread_.joinable()) {
      ws_.binary(binary);
      ws_.write(boost::asio::buffer(data));
      return;
    }
    std::promise<void> done;
    boost::asio::post(io_, [&] {
      boost::beast::error_code error;
      ws_.binary(binary);
      ws_.write(boost::asio::buffer(data), error);
      done.set_value();
    });
    done.get_future().wait();
  }

  void ReadNext() {
    ws_.async_read(buffer_, [this](boost::beast::error_code error, std::size_t) {
      std::lock_guard lock(mutex_);
      if (error) {
        closed_ = true;
        ready_.notify_all();
        return;
      }
      frames_.push_back(ReceivedFrame{!ws_.got_text(),
                                      boost::beast::buffers_to_string(buffer_.data()),
                                      std::chrono::steady_clock::now()});
      buffer_.consume(buffer_.size());
      ready_.notify_all();
      ReadNext();
    });
  }

  boost::asio::io_context io_;
  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<ReceivedFrame> frames_;
  std::deque<ReceivedFrame> skipped_;  // NextWhere's, on the caller's thread
  bool closed_ = false;
};

}  // namespace sortie::console::testing
