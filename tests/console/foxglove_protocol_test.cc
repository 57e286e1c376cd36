#include "app/console/foxglove_protocol.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace sortie::console {
namespace {

using nlohmann::json;

TEST(FoxgloveProtocol, MessageDataIsOpcodeSubscriptionAndTimestampLittleEndianThenPayload) {
  const std::string frame = EncodeMessageData(0x01020304u, 0x1122334455667788ull, "{}");
  ASSERT_EQ(frame.size(), 1u + 4u + 8u + 2u);
  const std::string expected_header("\x01\x04\x03\x02\x01\x88\x77\x66\x55\x44\x33\x22\x11", 13);
  EXPECT_EQ(frame.substr(0, 13), expected_header);
  EXPECT_EQ(frame.substr(13), "{}");
  std::string error;
  const auto decoded = DecodeMessageData(frame, &error);
  ASSERT_TRUE(decoded) << error;
  EXPECT_EQ(decoded->subscription_id, 0x01020304u);
  EXPECT_EQ(decoded->timestamp_ns, 0x1122334455667788ull);
  EXPECT_EQ(decoded->payload, "{}");
}

TEST(FoxgloveProtocol, ClientMessageDataRoundTripsAndShortFramesAreRefusedWithTheirSize) {
  const std::string frame = EncodeClientMessageData(7, R"({"event":"Abort"})");
  EXPECT_EQ(frame.substr(0, 5), std::string("\x01\x07\x00\x00\x00", 5));
  std::string error;
  const auto decoded = DecodeClientMessageData(frame, &error);
  ASSERT_TRUE(decoded) << error;
  EXPECT_EQ(decoded->channel_id, 7u);
  EXPECT_EQ(decoded->payload, R"({"event":"Abort"})");

  EXPECT_FALSE(DecodeClientMessageData(std::string("\x01\x07\x00", 3), &error));
  EXPECT_EQ(error, "binary frame of 3 bytes is shorter than the 5-byte Client Message Data header");
  EXPECT_FALSE(DecodeClientMessageData(std::string("\x02\x00\x00\x00\x00", 5), &error));
  EXPECT_EQ(error, "unsupported binary opcode 0x02");
  EXPECT_FALSE(DecodeClientMessageData("", &error));
}

TEST(FoxgloveProtocol, ServerInfoDeclaresClientPublishWithJson) {
  const json info = json::parse(ServerInfoJson("sortie", "s1"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "sortie");
  EXPECT_EQ(info["capabilities"], json::array({"clientPublish"}));
  EXPECT_EQ(info["supportedEncodings"], json::array({"json"}));
  EXPECT_EQ(info["sessionId"], "s1");
}

TEST(FoxgloveProtocol, AdvertiseListsJsonChannelsWithTheirJsonSchemas) {
  const std::vector<ChannelSpec> channels = {
      {3, "/sortie/state", "sortie.ActiveState", R"({"type":"object"})", true}};
  const json advertise = json::parse(AdvertiseJson(channels));
  EXPECT_EQ(advertise["op"], "advertise");
  ASSERT_EQ(advertise["channels"].size(), 1u);
  const json& channel = advertise["channels"][0];
  EXPECT_EQ(channel["id"], 3);
  EXPECT_EQ(channel["topic"], "/sortie/state");
  EXPECT_EQ(channel["encoding"], "json");
  EXPECT_EQ(channel["schemaName"], "sortie.ActiveState");
  EXPECT_EQ(channel["schemaEncoding"], "jsonschema");
  EXPECT_EQ(channel["schema"], R"({"type":"object"})");
}

TEST(FoxgloveProtocol, ParsesSubscribeUnsubscribeAndClientAdvertise) {
  std::string error;
  auto op = ParseClientOp(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":1,"channelId":5}]})",
      &error);
  ASSERT_TRUE(op) << error;
  EXPECT_EQ(op->kind, ClientOp::Kind::kSubscribe);
  ASSERT_EQ(op->subscriptions.size(), 2u);
  EXPECT_EQ(op->subscriptions[1].id, 1u);
  EXPECT_EQ(op->subscriptions[1].channel_id, 5u);

  op = ParseClientOp(R"({"op":"unsubscribe","subscriptionIds":[0,1]})", &error);
  ASSERT_TRUE(op) << error;
  EXPECT_EQ(op->kind, ClientOp::Kind::kUnsubscribe);
  EXPECT_EQ(op->ids, (std::vector<std::uint32_t>{0, 1}));

  op = ParseClientOp(
      R"({"op":"advertise","channels":[{"id":2,"topic":"/sortie/operator_event","encoding":"json","schemaName":"x"}]})",
      &error);
  ASSERT_TRUE(op) << error;
  EXPECT_EQ(op->kind, ClientOp::Kind::kAdvertise);
  ASSERT_EQ(op->channels.size(), 1u);
  EXPECT_EQ(op->channels[0].topic, "/sortie/operator_event");
  EXPECT_EQ(op->channels[0].encoding, "json");

  op = ParseClientOp(R"({"op":"getParameters","parameterNames":[]})", &error);
  ASSERT_TRUE(op) << error;
  EXPECT_EQ(op->kind, ClientOp::Kind::kOther);
  EXPECT_EQ(op->op, "getParameters");
}

TEST(FoxgloveProtocol, MalformedClientMessagesAreRefusedWithAReason) {
  std::string error;
  EXPECT_FALSE(ParseClientOp("not json", &error));
  EXPECT_EQ(error, "text frame is not JSON");
  EXPECT_FALSE(ParseClientOp("[1,2]", &error));
  EXPECT_EQ(error, "text frame is not a JSON object");
  EXPECT_FALSE(ParseClientOp(R"({"op":3})", &error));
  EXPECT_EQ(error, "message has no string field 'op'");
  EXPECT_FALSE(ParseClientOp(R"({"op":"subscribe"})", &error));
  EXPECT_EQ(error, "'subscribe' needs an array 'subscriptions'");
  EXPECT_FALSE(
      ParseClientOp(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})", &error));
  EXPECT_FALSE(ParseClientOp(
      R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})", &error));
  EXPECT_FALSE(ParseClientOp(R"({"op":"unsubscribe","subscriptionIds":["a"]})", &error));
  EXPECT_FALSE(ParseClientOp(R"({"op":"advertise","channels":[{"id":1}]})", &error));
}

}  // namespace
}  // namespace sortie::console
