#include "app/console/console_server.h"

#include <atomic>
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <map>
#include <mutex>
#include <thread>

namespace sortie::console {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

bool OffersSubprotocol(std::string_view header) {
  // "a, foxglove.websocket.v1, b": a comma-separated list.
  std::size_t start = 0;
  while (start <= header.size()) {
    std::size_t end = header.find(',', start);
    if (end == std::string_view::npos) end = header.size();
    std::string_view item = header.substr(start, end - start);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item == kSubprotocol) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

// One WebSocket client.
class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(ConsoleServer::Impl& server, tcp::socket socket, std::uint64_t id);
  void Accept(http::request<http::string_body> request);
  // Any thread.
  void Enqueue(std::shared_ptr<const std::string> frame, bool binary);
  // Any thread: the subscription id for `channel`, or false.
  bool SubscriptionFor(std::uint32_t channel, std::uint32_t* subscription) const;
  ClientStats Stats() const;
  std::uint64_t id() const { return id_; }
  void Close();

 private:
  struct Frame {
    std::shared_ptr<const std::string> data;
    bool binary = false;
  };
  void Read();
  void OnRead(beast::error_code error);
  void HandleText(const std::string& text);
  void HandleBinary(const std::string& frame);
  void WriteNext();
  void Finish();

  ConsoleServer::Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  const std::uint64_t id_;
  beast::flat_buffer buffer_;
  std::map<std::uint32_t, ClientChannel> client_channels_;  // network thread only

  mutable std::mutex mutex_;  // guards everything below
  std::deque<Frame> queue_;
  bool writing_ = false;
  bool kick_posted_ = false;
  bool open_ = false;
  std::uint64_t sent_ = 0;
  std::uint64_t dropped_ = 0;
  std::map<std::uint32_t, std::uint32_t> subscription_of_channel_;
  std::map<std::uint32_t, std::uint32_t> channel_of_subscription_;
};

class ConsoleServer::Impl {
 public:
  Impl(ServerOptions options, std::vector<ChannelSpec> channels, ClientPublishHandler handler)
      : options_(std::move(options)),
        channels_(std::move(channels)),
        handler_(std::move(handler)),
        acceptor_(io_) {
    for (const ChannelSpec& channel : channels_) {
      if (channel.latched) latched_[channel.id];
    }
  }

  std::string Start() {
    beast::error_code error;
    const asio::ip::address address = asio::ip::make_address(options_.address, error);
    if (error) return "'" + options_.address + "' is not an IP address";
    const tcp::endpoint endpoint(address, options_.port);
    const std::string where = options_.address + ":" + std::to_string(options_.port);
    acceptor_.open(endpoint.protocol(), error);
    if (!error) acceptor_.set_option(asio::socket_base::reuse_address(true), error);
    if (!error) acceptor_.bind(endpoint, error);
    if (!error) acceptor_.listen(asio::socket_base::max_listen_connections, error);
    if (error) return "cannot listen on " + where + ": " + error.message();
    port_ = acceptor_.local_endpoint().port();
    Accept();
    thread_ = std::thread([this] { io_.run(); });
    return "";
  }

  void Stop() {
    if (!thread_.joinable()) return;
    // Abandons pending writes (a stalled client must not hold up the end of a run); sockets close
    // when their sessions are destroyed with the loop's handlers.
    io_.stop();
    thread_.join();
    beast::error_code ignored;
    acceptor_.close(ignored);
    std::lock_guard lock(sessions_mutex_);
    sessions_.clear();
  }

  void Publish(std::uint32_t channel_id, std::uint64_t timestamp_ns, std::string_view payload) {
    if (const auto it = latched_.find(channel_id); it != latched_.end()) {
      std::lock_guard lock(latched_mutex_);
      it->second = Latched{true, timestamp_ns, std::string(payload)};
    }
    std::vector<std::shared_ptr<WebSocketSession>> sessions;
    {
      std::lock_guard lock(sessions_mutex_);
      sessions = sessions_;
    }
    for (const auto& session : sessions) {
      std::uint32_t subscription = 0;
      if (!session->SubscriptionFor(channel_id, &subscription)) continue;
      session->Enqueue(std::make_shared<const std::string>(
                           EncodeMessageData(subscription, timestamp_ns, payload)),
                       /*binary=*/true);
    }
  }

  // Network thread: sends a latched channel's last message to a new subscription.
  void SendLatched(WebSocketSession& session, std::uint32_t channel_id,
                   std::uint32_t subscription) {
    const auto it = latched_.find(channel_id);
    if (it == latched_.end()) return;
    std::lock_guard lock(latched_mutex_);
    if (!it->second.present) return;
    session.Enqueue(std::make_shared<const std::string>(EncodeMessageData(
                        subscription, it->second.timestamp_ns, it->second.payload)),
                    true);
  }

  std::shared_ptr<WebSocketSession> Find(std::uint64_t client) const {
    std::lock_guard lock(sessions_mutex_);
    for (const auto& session : sessions_) {
      if (session->id() == client) return session;
    }
    return nullptr;
  }

  void Register(std::shared_ptr<WebSocketSession> session) {
    std::lock_guard lock(sessions_mutex_);
    sessions_.push_back(std::move(session));
  }
  void Unregister(const WebSocketSession* session) {
    std::lock_guard lock(sessions_mutex_);
    for (auto it = sessions_.begin(); it != sessions_.end(); ++it) {
      if (it->get() == session) {
        dropped_by_gone_ += (*it)->Stats().dropped;
        sessions_.erase(it);
        return;
      }
    }
  }

  std::vector<ClientStats> Clients() const {
    std::lock_guard lock(sessions_mutex_);
    std::vector<ClientStats> out;
    for (const auto& session : sessions_) out.push_back(session->Stats());
    return out;
  }
  std::uint64_t TotalDropped() const {
    std::lock_guard lock(sessions_mutex_);
    std::uint64_t total = dropped_by_gone_;
    for (const auto& session : sessions_) total += session->Stats().dropped;
    return total;
  }

  bool HasChannel(std::uint32_t id) const {
    for (const ChannelSpec& channel : channels_) {
      if (channel.id == id) return true;
    }
    return false;
  }

  const ServerOptions& options() const { return options_; }
  const std::vector<ChannelSpec>& channels() const { return channels_; }
  const ClientPublishHandler& handler() const { return handler_; }
  asio::io_context& io() { return io_; }
  std::uint16_t port() const { return port_; }
  const std::string& session_id() const { return session_id_; }

 private:
  friend class HttpSession;
  void Accept();

  struct Latched {
    bool present = false;
    std::uint64_t timestamp_ns = 0;
    std::string payload;
  };

  ServerOptions options_;
  std::vector<ChannelSpec> channels_;
  ClientPublishHandler handler_;
  asio::io_context io_;
  tcp::acceptor acceptor_;
  std::thread thread_;
  std::uint16_t port_ = 0;
  std::string session_id_ = "sortie";
  std::atomic<std::uint64_t> next_client_{1};

  mutable std::mutex sessions_mutex_;
  std::vector<std::shared_ptr<WebSocketSession>> sessions_;
  std::uint64_t dropped_by_gone_ = 0;

  std::mutex latched_mutex_;
  std::map<std::uint32_t, Latched> latched_;  // keys fixed at construction

 public:
  std::uint64_t NextClientId() { return next_client_++; }
};

// One HTTP connection: serves assets until it upgrades to a WebSocket or closes.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(ConsoleServer::Impl& server, tcp::socket socket)
      : server_(server), stream_(std::move(socket)) {}

  void Read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(16 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code error, std::size_t) { self->OnRead(error); });
  }

 private:
  void OnRead(beast::error_code error) {
    if (error) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
      return;
    }
    http::request<http::string_body> request = parser_->release();
    if (websocket::is_upgrade(request)) {
      const auto offered = request[http::field::sec_websocket_protocol];
      if (!OffersSubprotocol(std::string_view(offered.data(), offered.size()))) {
        Respond(request, http::status::bad_request, "text/plain",
                "sortie's console speaks the WebSocket subprotocol foxglove.websocket.v1\n");
        return;
      }
      stream_.expires_never();
      if (server_.options().send_buffer_bytes > 0) {
        beast::error_code ignored;
        stream_.socket().set_option(
            asio::socket_base::send_buffer_size(server_.options().send_buffer_bytes), ignored);
      }
      auto session = std::make_shared<WebSocketSession>(server_, stream_.release_socket(),
                                                        server_.NextClientId());
      session->Accept(std::move(request));
      return;
    }
    if (request.method() != http::verb::get && request.method() != http::verb::head) {
      Respond(request, http::status::method_not_allowed, "text/plain", "GET only\n");
      return;
    }
    std::string_view target(request.target().data(), request.target().size());
    target = target.substr(0, target.find('?'));
    for (const Asset& asset : server_.options().assets) {
      if (asset.path == target) {
        Respond(request, http::status::ok, asset.content_type, asset.body);
        return;
      }
    }
    Respond(request, http::status::not_found, "text/plain", "not found\n");
  }

  void Respond(const http::request<http::string_body>& request, http::status status,
               const std::string& content_type, const std::string& body) {
    auto response = std::make_shared<http::response<http::string_body>>(status, request.version());
    response->set(http::field::server, "sortie");
    response->set(http::field::content_type, content_type);
    response->set(http::field::cache_control, "no-store");
    response->keep_alive(request.keep_alive());
    if (request.method() != http::verb::head) response->body() = body;
    response->prepare_payload();
    http::async_write(stream_, *response,
                      [self = shared_from_this(), response](beast::error_code error, std::size_t) {
                        if (error || !response->keep_alive()) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
                          return;
                        }
                        self->Read();
                      });
  }

  ConsoleServer::Impl& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

void ConsoleServer::Impl::Accept() {
  acceptor_.async_accept(asio::make_strand(io_),
                         [this](beast::error_code error, tcp::socket socket) {
                           if (error) {
                             if (error == asio::error::operation_aborted || !acceptor_.is_open())
                               return;
                           } else {
                             std::make_shared<HttpSession>(*this, std::move(socket))->Read();
                           }
                           Accept();
                         });
}

WebSocketSession::WebSocketSession(ConsoleServer::Impl& server, tcp::socket socket,
                                   std::uint64_t id)
    : server_(server), ws_(std::move(socket)), id_(id) {}

void WebSocketSession::Accept(http::request<http::string_body> request) {
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
    response.set(http::field::server, "sortie");
    response.set(http::field::sec_websocket_protocol, std::string(kSubprotocol));
  }));
  ws_.read_message_max(server_.options().max_client_message_bytes);
  ws_.async_accept(request, [self = shared_from_this()](beast::error_code error) {
    if (error) return;
    {
      std::lock_guard lock(self->mutex_);
      self->open_ = true;
    }
    self->server_.Register(self);
    self->Enqueue(std::make_shared<const std::string>(
                      ServerInfoJson(self->server_.options().name, self->server_.session_id())),
                  false);
    self->Enqueue(std::make_shared<const std::string>(AdvertiseJson(self->server_.channels())),
                  false);
    self->Read();
  });
}

void WebSocketSession::Enqueue(std::shared_ptr<const std::string> frame, bool binary) {
  std::lock_guard lock(mutex_);
  if (!open_) return;
  if (queue_.size() >= server_.options().client_queue_limit) {
    ++dropped_;
    return;
  }
  queue_.push_back(Frame{std::move(frame), binary});
  if (!writing_ && !kick_posted_) {
    kick_posted_ = true;
    asio::post(ws_.get_executor(), [self = shared_from_this()] { self->WriteNext(); });
  }
}

void WebSocketSession::WriteNext() {
  Frame frame;
  {
    std::lock_guard lock(mutex_);
    kick_posted_ = false;
    if (writing_ || queue_.empty() || !open_) return;
    writing_ = true;
    frame = queue_.front();
  }
  ws_.binary(frame.binary);
  ws_.async_write(asio::buffer(*frame.data),
                  [self = shared_from_this(), frame](beast::error_code error, std::size_t) {
                    {
                      std::lock_guard lock(self->mutex_);
                      self->writing_ = false;
                      if (!self->queue_.empty()) self->queue_.pop_front();
                      if (!error) ++self->sent_;
                    }
                    if (error) {
                      self->Finish();
                      return;
                    }
                    self->WriteNext();
                  });
}

void WebSocketSession::Read() {
  ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code error, std::size_t) {
    self->OnRead(error);
  });
}

void WebSocketSession::OnRead(beast::error_code error) {
  if (error) {
    Finish();
    return;
  }
  const std::string data = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  if (ws_.got_text()) {
    HandleText(data);
  } else {
    HandleBinary(data);
  }
  Read();
}

void WebSocketSession::HandleText(const std::string& text) {
  std::string error;
  const std::optional<ClientOp> op = ParseClientOp(text, &error);
  const auto status = [this](int level, const std::string& message) {
    Enqueue(std::make_shared<const std::string>(StatusJson(level, message)), false);
  };
  if (!op) {
    status(2, error);
    return;
  }
  switch (op->kind) {
    case ClientOp::Kind::kSubscribe:
      for (const Subscription& subscription : op->subscriptions) {
        if (!server_.HasChannel(subscription.channel_id)) {
          status(1, "no channel " + std::to_string(subscription.channel_id));
          continue;
        }
        {
          std::lock_guard lock(mutex_);
          if (channel_of_subscription_.count(subscription.id) != 0 ||
              subscription_of_channel_.count(subscription.channel_id) != 0) {
            error = "subscription " + std::to_string(subscription.id) + " or channel " +
                    std::to_string(subscription.channel_id) + " is already subscribed";
          } else {
            subscription_of_channel_[subscription.channel_id] = subscription.id;
            channel_of_subscription_[subscription.id] = subscription.channel_id;
            error.clear();
          }
        }
        if (!error.empty()) {
          status(1, error);
          continue;
        }
        server_.SendLatched(*this, subscription.channel_id, subscription.id);
      }
      break;
    case ClientOp::Kind::kUnsubscribe: {
      std::lock_guard lock(mutex_);
      for (std::uint32_t id : op->ids) {
        const auto it = channel_of_subscription_.find(id);
        if (it == channel_of_subscription_.end()) continue;
        subscription_of_channel_.erase(it->second);
        channel_of_subscription_.erase(it);
      }
      break;
    }
    case ClientOp::Kind::kAdvertise:
      for (const ClientChannel& channel : op->channels) {
        if (channel.encoding != "json") {
          status(2, "channel '" + channel.topic + "': only the json encoding is supported");
          continue;
        }
        client_channels_[channel.id] = channel;
      }
      break;
    case ClientOp::Kind::kUnadvertise:
      for (std::uint32_t id : op->ids) client_channels_.erase(id);
      break;
    case ClientOp::Kind::kOther:
      status(1, "op '" + op->op + "' is not supported by this server");
      break;
  }
}

void WebSocketSession::HandleBinary(const std::string& frame) {
  std::string error;
  const std::optional<ClientMessageData> data = DecodeClientMessageData(frame, &error);
  if (!data) {
    Enqueue(std::make_shared<const std::string>(StatusJson(2, error)), false);
    return;
  }
  const auto it = client_channels_.find(data->channel_id);
  if (it == client_channels_.end()) {
    Enqueue(std::make_shared<const std::string>(StatusJson(
                2, "client channel " + std::to_string(data->channel_id) + " was not advertised")),
            false);
    return;
  }
  if (server_.handler()) server_.handler()(id_, it->second, data->payload);
}

bool WebSocketSession::SubscriptionFor(std::uint32_t channel, std::uint32_t* subscription) const {
  std::lock_guard lock(mutex_);
  const auto it = subscription_of_channel_.find(channel);
  if (it == subscription_of_channel_.end()) return false;
  *subscription = it->second;
  return true;
}

ClientStats WebSocketSession::Stats() const {
  std::lock_guard lock(mutex_);
  return ClientStats{id_, queue_.size(), sent_, dropped_, subscription_of_channel_.size()};
}

void WebSocketSession::Close() {
  {
    std::lock_guard lock(mutex_);
    if (!open_) return;
  }
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
  beast::get_lowest_layer(ws_).socket().close(ignored);
}

void WebSocketSession::Finish() {
  {
    std::lock_guard lock(mutex_);
    if (!open_) return;
    open_ = false;
    queue_.clear();
  }
  server_.Unregister(this);
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().close(ignored);
}

ConsoleServer::ConsoleServer(ServerOptions options, std::vector<ChannelSpec> channels,
                             ClientPublishHandler handler)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(channels), std::move(handler))) {}

ConsoleServer::~ConsoleServer() { Stop(); }

std::string ConsoleServer::Start() { return impl_->Start(); }
void ConsoleServer::Stop() { impl_->Stop(); }
std::uint16_t ConsoleServer::port() const { return impl_->port(); }

void ConsoleServer::Publish(std::uint32_t channel_id, std::uint64_t timestamp_ns,
                            std::string_view payload) {
  impl_->Publish(channel_id, timestamp_ns, payload);
}

void ConsoleServer::SendStatus(std::uint64_t client, int level, std::string_view message) {
  if (const auto session = impl_->Find(client)) {
    session->Enqueue(std::make_shared<const std::string>(StatusJson(level, message)), false);
  }
}

std::vector<ClientStats> ConsoleServer::clients() const { return impl_->Clients(); }
std::uint64_t ConsoleServer::total_dropped() const { return impl_->TotalDropped(); }

}  // namespace sortie::console
