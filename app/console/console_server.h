// The console's network side: one Boost.Asio thread serving HTTP (the console page and its
// assets, from memory) and WebSocket connections speaking foxglove.websocket.v1
// (foxglove_protocol.h) on one port.
//
// Contract:
//  * Publish() may be called from any thread and never waits on a client: each client has a
//    bounded queue of outgoing frames; a frame that does not fit is dropped for that client alone
//    and counted (ClientStats::dropped). A stalled or vanished client therefore costs the
//    publisher one queue check per message and nothing else.
//  * Client Message Data frames on a channel the client advertised reach the handler on the
//    network thread; the handler must not block (post to the engine, which is thread-safe).
//  * Bad input from a client (malformed JSON, unknown ids, oversized frames, short binary
//    frames) gets a status message or closes that client; it never stops the server.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "app/console/foxglove_protocol.h"

namespace sortie::console {

// A file served over HTTP GET, from memory.
struct Asset {
  std::string path;          // "/", "/console.js"
  std::string content_type;  // "text/html; charset=utf-8"
  std::string body;
};

struct ServerOptions {
  std::string address = "127.0.0.1";      // loopback unless the user gives an address
  std::uint16_t port = 0;                 // 0: a free port chosen by the OS (see port())
  std::string name = "sortie";            // serverInfo's name
  std::size_t client_queue_limit = 1024;  // frames queued per client before its frames drop
  int send_buffer_bytes = 0;              // SO_SNDBUF of client sockets; 0: the OS default
  std::size_t max_client_message_bytes = 64 * 1024;  // larger client frames close the client
  std::vector<Asset> assets;
};

struct ClientStats {
  std::uint64_t id = 0;       // 1, 2, ... in connection order
  std::size_t queued = 0;     // frames waiting to be written
  std::uint64_t sent = 0;     // frames written
  std::uint64_t dropped = 0;  // frames dropped because the queue was full
  std::size_t subscriptions = 0;
};

class ConsoleServer {
 public:
  // Network thread: a Client Message Data frame from `client` on its advertised `channel`.
  using ClientPublishHandler = std::function<void(
      std::uint64_t client, const ClientChannel& channel, const std::string& payload)>;

  ConsoleServer(ServerOptions options, std::vector<ChannelSpec> channels,
                ClientPublishHandler handler);
  ~ConsoleServer();  // Stop()s
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  // Binds and listens, then starts the network thread. Returns "" or why it could not
  // ("cannot listen on 127.0.0.1:80: Permission denied", "'x.y' is not an IP address").
  std::string Start();
  // Closes every connection and joins the network thread. Idempotent.
  void Stop();
  // The bound port (after Start).
  std::uint16_t port() const;

  // Any thread: sends `payload` on `channel_id` to every client subscribed to it, stamped with
  // `timestamp_ns`. A latched channel's last message is also kept for later subscribers.
  void Publish(std::uint32_t channel_id, std::uint64_t timestamp_ns, std::string_view payload);
  // Any thread: a status message to one client (no-op if it has gone).
  void SendStatus(std::uint64_t client, int level, std::string_view message);

  // Any thread: a snapshot of the connected clients.
  std::vector<ClientStats> clients() const;
  // Frames dropped over the server's life, clients gone included.
  std::uint64_t total_dropped() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace sortie::console
