#include "app/console/console_server.h"

#include <gtest/gtest.h>

#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/console/ws_test_client.h"

namespace sortie::console {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;
using testing::ReceivedFrame;
using testing::TestClient;

constexpr milliseconds kWait{10000};  // bound of every wait on the network

std::vector<ChannelSpec> TwoChannels() {
  return {{1, "/a", "A", R"({"type":"object"})", false},
          {2, "/b", "B", R"({"type":"object"})", true}};
}

ServerOptions LoopbackOptions() {
  ServerOptions options;
  options.assets.push_back({"/", "text/html", "<p>console</p>"});
  return options;
}

json NextJson(TestClient& client, const std::string& op) {
  const auto frame = client.NextWhere(
      [&](const ReceivedFrame& f) { return !f.binary && json::parse(f.data)["op"] == op; }, kWait);
  if (!frame) return json();
  return json::parse(frame->data);
}

std::optional<MessageData> NextMessage(TestClient& client) {
  const auto frame = client.NextWhere([](const ReceivedFrame& f) { return f.binary; }, kWait);
  if (!frame) return std::nullopt;
  std::string error;
  return DecodeMessageData(frame->data, &error);
}

// Polls `condition` every 5 ms for at most kWait (a bounded wait, not a timing assertion).
template <typename Condition>
bool Eventually(Condition condition) {
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return condition();
}

int HttpGet(std::uint16_t port, const std::string& target, std::string* body) {
  namespace beast = boost::beast;
  namespace http = beast::http;
  boost::asio::io_context io;
  beast::tcp_stream stream(io);
  stream.connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> request(http::verb::get, target, 11);
  request.set(http::field::host, "127.0.0.1");
  http::write(stream, request);
  beast::flat_buffer buffer;
  http::response<http::string_body> response;
  http::read(stream, buffer, response);
  *body = response.body();
  return response.result_int();
}

TEST(ConsoleServer, ServesItsAssetsOverHttpAndNothingElse) {
  ConsoleServer server(LoopbackOptions(), TwoChannels(), nullptr);
  ASSERT_EQ(server.Start(), "");
  std::string body;
  EXPECT_EQ(HttpGet(server.port(), "/?token=abc", &body), 200);
  EXPECT_EQ(body, "<p>console</p>");
  EXPECT_EQ(HttpGet(server.port(), "/etc/passwd", &body), 404);
}

TEST(ConsoleServer, ReportsAnAddressItCannotUse) {
  ServerOptions options = LoopbackOptions();
  options.address = "not-an-address";
  ConsoleServer bad(options, TwoChannels(), nullptr);
  EXPECT_EQ(bad.Start(), "'not-an-address' is not an IP address");

  ConsoleServer first(LoopbackOptions(), TwoChannels(), nullptr);
  ASSERT_EQ(first.Start(), "");
  options = LoopbackOptions();
  options.port = first.port();
  ConsoleServer second(options, TwoChannels(), nullptr);
  EXPECT_NE(second.Start().find("cannot listen on 127.0.0.1:" + std::to_string(first.port())),
            std::string::npos);
}

TEST(ConsoleServer, RefusesAWebSocketWithoutTheFoxgloveSubprotocol) {
  ConsoleServer server(LoopbackOptions(), TwoChannels(), nullptr);
  ASSERT_EQ(server.Start(), "");
  EXPECT_THROW(TestClient(server.port(), TestClient::Mode::kReading, "chat"),
               boost::system::system_error);
}

TEST(ConsoleServer, GreetsWithServerInfoThenAdvertisesEveryChannel) {
  ConsoleServer server(LoopbackOptions(), TwoChannels(), nullptr);
  ASSERT_EQ(server.Start(), "");
  TestClient client(server.port());
  const auto first = client.Next(kWait);
  ASSERT_TRUE(first);
  EXPECT_EQ(json::parse(first->data)["op"], "serverInfo");
  const auto second = client.Next(kWait);
  ASSERT_TRUE(second);
  const json advertise = json::parse(second->data);
  EXPECT_EQ(advertise["op"], "advertise");
  ASSERT_EQ(advertise["channels"].size(), 2u);
  EXPECT_EQ(advertise["channels"][1]["topic"], "/b");
}

TEST(ConsoleServer, SubscribersGetMessageDataWithTheirOwnSubscriptionIdUntilTheyUnsubscribe) {
  ConsoleServer server(LoopbackOptions(), TwoChannels(), nullptr);
  ASSERT_EQ(server.Start(), "");
  TestClient client(server.port());
  ASSERT_FALSE(NextJson(client, "advertise").is_null());
  client.SendText(
      R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1},{"id":9,"channelId":2}]})");
  ASSERT_TRUE(Eventually([&] {
    const auto clients = server.clients();
    return clients.size() == 1 && clients[0].subscriptions == 2;
  }));
  server.Publish(1, 1500000000, R"({"n":1})");
  auto message = NextMessage(client);
  ASSERT_TRUE(message);
  EXPECT_EQ(message->subscription_id, 7u);
  EXPECT_EQ(message->timestamp_ns, 1500000000u);
  EXPECT_EQ(message->payload, R"({"n":1})");

  client.SendText(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  ASSERT_TRUE(Eventually([&] { return server.clients()[0].subscriptions == 1; }));
  server.Publish(1, 2, R"({"n":2})");  // no longer subscribed: not sent
  server.Publish(2, 3, R"({"n":3})");
  message = NextMessage(client);
  ASSERT_TRUE(message);
  EXPECT_EQ(message->subscription_id, 9u);
  EXPECT_EQ(message->payload, R"({"n":3})");
}

TEST(ConsoleServer, ALatchedChannelGivesItsLastMessageToANewSubscriber) {
  ConsoleServer server(LoopbackOptions(), TwoChannels(), nullptr);
  ASSERT_EQ(server.Start(), "");
  server.Publish(2, 10, R"({"old":true})");
  server.Publish(2, 20, R"({"last":true})");
  server.Publish(1, 30, R"({"unlatched":true})");
  TestClient client(server.port());
  ASSERT_FALSE(NextJson(client, "advertise").is_null());
  client.SendText(
      R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":2,"channelId":2}]})");
  const auto message = NextMessage(client);
  ASSERT_TRUE(message);
  EXPECT_EQ(message->subscription_id, 2u);
  EXPECT_EQ(message->timestamp_ns, 20u);
  EXPECT_EQ(message->payload, R"({"last":true})");
}

TEST(ConsoleServer, ClientMessagesReachTheHandlerOnlyOnAnAdvertisedChannel) {
  std::mutex mutex;
  std::vector<std::string> received;
  ConsoleServer server(
      LoopbackOptions(), TwoChannels(),
      [&](std::uint64_t, const ClientChannel& channel, const std::string& payload) {
        std::lock_guard lock(mutex);
        received.push_back(channel.topic + " " + payload);
      });
  ASSERT_EQ(server.Start(), "");
  TestClient client(server.port());
  ASSERT_FALSE(NextJson(client, "advertise").is_null());
  client.SendBinary(EncodeClientMessageData(4, "{}"));
  json status = NextJson(client, "status");
  EXPECT_EQ(status["level"], 2);
  EXPECT_EQ(status["message"], "client channel 4 was not advertised");

  client.SendText(
      R"({"op":"advertise","channels":[{"id":4,"topic":"/ops","encoding":"json","schemaName":"x"}]})");
  client.SendBinary(EncodeClientMessageData(4, R"({"x":1})"));
  ASSERT_TRUE(Eventually([&] {
    std::lock_guard lock(mutex);
    return !received.empty();
  }));
  std::lock_guard lock(mutex);
  EXPECT_EQ(received, (std::vector<std::string>{R"(/ops {"x":1})"}));
}

TEST(ConsoleServer, MalformedFramesGetAnErrorStatusAndTheConnectionGoesOn) {
  ConsoleServer server(LoopbackOptions(), TwoChannels(), nullptr);
  ASSERT_EQ(server.Start(), "");
  TestClient client(server.port());
  ASSERT_FALSE(NextJson(client, "advertise").is_null());
  client.SendText("{not json");
  EXPECT_EQ(NextJson(client, "status")["message"], "text frame is not JSON");
  client.SendBinary(std::string("\x01\x02", 2));
  EXPECT_EQ(NextJson(client, "status")["message"],
            "binary frame of 2 bytes is shorter than the 5-byte Client Message Data header");
  client.SendText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})");
  EXPECT_EQ(NextJson(client, "status")["message"], "no channel 99");
  client.SendText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  ASSERT_TRUE(Eventually([&] { return server.clients()[0].subscriptions == 1; }));
  server.Publish(1, 5, "{}");
  EXPECT_TRUE(NextMessage(client));
}

TEST(ConsoleServer, AStalledClientDropsItsOwnMessagesAndNeitherBlocksPublicationNorOthers) {
  ServerOptions options = LoopbackOptions();
  options.client_queue_limit = 16;
  options.send_buffer_bytes = 4096;
  ConsoleServer server(options, TwoChannels(), nullptr);
  ASSERT_EQ(server.Start(), "");
  TestClient stalled(server.port(), TestClient::Mode::kStalled);
  stalled.SendText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  TestClient viewer(server.port());
  ASSERT_FALSE(NextJson(viewer, "advertise").is_null());
  viewer.SendText(R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":1}]})");
  ASSERT_TRUE(Eventually([&] {
    const auto clients = server.clients();
    return clients.size() == 2 && clients[0].subscriptions == 1 && clients[1].subscriptions == 1;
  }));

  // 2000 messages of 4 KiB (8 MB) to a client that reads nothing: every Publish returns, the
  // stalled client's queue stays bounded and the rest is dropped and counted.
  const int kMessages = 2000;
  const std::string payload(4096, 'x');
  for (int i = 0; i < kMessages; ++i) server.Publish(1, i, payload);

  const auto stats_of = [&](std::uint64_t id) {
    for (const ClientStats& stats : server.clients()) {
      if (stats.id == id) return stats;
    }
    return ClientStats{};
  };
  const ClientStats stalled_stats = stats_of(1);
  EXPECT_LE(stalled_stats.queued, 16u);
  EXPECT_GT(stalled_stats.dropped, static_cast<std::uint64_t>(kMessages / 2));
  // Every frame meant for it is accounted for: greeting (2) + messages = sent + queued + dropped.
  EXPECT_EQ(stalled_stats.sent + stalled_stats.queued + stalled_stats.dropped,
            static_cast<std::uint64_t>(2 + kMessages));
  EXPECT_EQ(server.total_dropped(), stalled_stats.dropped + stats_of(2).dropped);

  // The viewer drains, then gets what is published next.
  ASSERT_TRUE(Eventually([&] { return stats_of(2).queued == 0; }));
  server.Publish(1, 99999, R"({"marker":true})");
  const auto marker = viewer.NextWhere(
      [](const ReceivedFrame& f) {
        return f.binary && f.data.size() > 13 && f.data.substr(13) == R"({"marker":true})";
      },
      kWait);
  EXPECT_TRUE(marker);
  EXPECT_LE(stats_of(1).queued, 16u);
}

}  // namespace
}  // namespace sortie::console
