// The Foxglove WebSocket protocol, `foxglove.websocket.v1`, as the console speaks it: the server's
// JSON messages (serverInfo, advertise, status), its binary Message Data frame, and the parsing
// of what a client sends (subscribe, unsubscribe, client advertise/unadvertise, Client Message
// Data). Pure functions over bytes and text: the server (console_server.h) does the I/O.
//
// Facts of the protocol used here (its public spec, docs/spec.md of foxglove/ws-protocol):
//  * text frames are JSON objects with an `op` field; binary frames start with a 1-byte opcode;
//    integers in binary frames are little-endian;
//  * server Message Data: 0x01, uint32 subscription id, uint64 timestamp (ns), payload;
//  * client Message Data: 0x01, uint32 client channel id, payload.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sortie::console {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::uint8_t kMessageDataOpcode = 0x01;
inline constexpr std::uint8_t kClientMessageDataOpcode = 0x01;

// A server channel: JSON-encoded messages described by a JSON Schema.
struct ChannelSpec {
  std::uint32_t id = 0;
  std::string topic;        // "/sortie/state"
  std::string schema_name;  // "sortie.ActiveState", "foxglove.SceneUpdate"
  std::string schema;       // a JSON Schema document (text)
  bool latched = false;     // the last message is sent to each new subscriber at once
};

// {"op":"serverInfo",...}: capabilities ["clientPublish"], supportedEncodings ["json"].
std::string ServerInfoJson(std::string_view name, std::string_view session_id);
// {"op":"advertise","channels":[...]} with encoding "json" and schemaEncoding "jsonschema".
std::string AdvertiseJson(std::span<const ChannelSpec> channels);
// {"op":"status","level":L,"message":M}; level 0 info, 1 warning, 2 error.
std::string StatusJson(int level, std::string_view message);

// The server's binary Message Data frame.
std::string EncodeMessageData(std::uint32_t subscription_id, std::uint64_t timestamp_ns,
                              std::string_view payload);

struct MessageData {
  std::uint32_t subscription_id = 0;
  std::uint64_t timestamp_ns = 0;
  std::string payload;
};
// Reads a server Message Data frame (used by tests and the load client); nullopt and `error` for
// anything else.
std::optional<MessageData> DecodeMessageData(std::string_view frame, std::string* error);

// The client's binary Message Data frame.
struct ClientMessageData {
  std::uint32_t channel_id = 0;
  std::string payload;
};
std::string EncodeClientMessageData(std::uint32_t channel_id, std::string_view payload);
// nullopt and `error` ("binary frame of 3 bytes is shorter than the 5-byte header", "unknown
// binary opcode 0x07") for a malformed frame.
std::optional<ClientMessageData> DecodeClientMessageData(std::string_view frame,
                                                         std::string* error);

struct ClientChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;
  std::string schema_name;
};

struct Subscription {
  std::uint32_t id = 0;
  std::uint32_t channel_id = 0;
};

// One JSON message of a client.
struct ClientOp {
  enum class Kind { kSubscribe, kUnsubscribe, kAdvertise, kUnadvertise, kOther };
  Kind kind = Kind::kOther;
  std::string op;                           // as sent (kOther: an op this server ignores)
  std::vector<Subscription> subscriptions;  // kSubscribe
  std::vector<std::uint32_t> ids;           // kUnsubscribe: subscription ids; kUnadvertise
  std::vector<ClientChannel> channels;      // kAdvertise
};
// nullopt and `error` for text that is not JSON, not an object, has no string `op`, or whose
// fields for a known op have the wrong shape.
std::optional<ClientOp> ParseClientOp(std::string_view text, std::string* error);

}  // namespace sortie::console
