#include "app/console/foxglove_protocol.h"

#include <cstdio>

#include <nlohmann/json.hpp>

namespace sortie::console {

namespace {

using nlohmann::json;

void PutLittleEndian(std::string& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

std::uint64_t GetLittleEndian(std::string_view in, std::size_t offset, int bytes) {
  std::uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) {
    value |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[offset + i])) << (8 * i);
  }
  return value;
}

bool ReadUint32(const json& object, const char* key, std::uint32_t* out) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_unsigned()) return false;
  const std::uint64_t value = it->get<std::uint64_t>();
  if (value > 0xFFFFFFFFu) return false;
  *out = static_cast<std::uint32_t>(value);
  return true;
}

bool ReadString(const json& object, const char* key, std::string* out) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_string()) return false;
  *out = it->get<std::string>();
  return true;
}

}  // namespace

std::string ServerInfoJson(std::string_view name, std::string_view session_id) {
  return json{{"op", "serverInfo"},
              {"name", name},
              {"capabilities", json::array({"clientPublish"})},
              {"supportedEncodings", json::array({"json"})},
              {"metadata", json::object()},
              {"sessionId", session_id}}
      .dump();
}

std::string AdvertiseJson(std::span<const ChannelSpec> channels) {
  json list = json::array();
  for (const ChannelSpec& channel : channels) {
    list.push_back({{"id", channel.id},
                    {"topic", channel.topic},
                    {"encoding", "json"},
                    {"schemaName", channel.schema_name},
                    {"schema", channel.schema},
                    {"schemaEncoding", "jsonschema"}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string StatusJson(int level, std::string_view message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

std::string EncodeMessageData(std::uint32_t subscription_id, std::uint64_t timestamp_ns,
                              std::string_view payload) {
  std::string frame;
  frame.reserve(13 + payload.size());
  frame.push_back(static_cast<char>(kMessageDataOpcode));
  PutLittleEndian(frame, subscription_id, 4);
  PutLittleEndian(frame, timestamp_ns, 8);
  frame.append(payload);
  return frame;
}

std::optional<MessageData> DecodeMessageData(std::string_view frame, std::string* error) {
  if (frame.size() < 13) {
    *error = "binary frame of " + std::to_string(frame.size()) +
             " bytes is shorter than the 13-byte Message Data header";
    return std::nullopt;
  }
  if (static_cast<std::uint8_t>(frame[0]) != kMessageDataOpcode) {
    *error = "not a Message Data frame";
    return std::nullopt;
  }
  MessageData data;
  data.subscription_id = static_cast<std::uint32_t>(GetLittleEndian(frame, 1, 4));
  data.timestamp_ns = GetLittleEndian(frame, 5, 8);
  data.payload = std::string(frame.substr(13));
  return data;
}

std::string EncodeClientMessageData(std::uint32_t channel_id, std::string_view payload) {
  std::string frame;
  frame.push_back(static_cast<char>(kClientMessageDataOpcode));
  PutLittleEndian(frame, channel_id, 4);
  frame.append(payload);
  return frame;
}

std::optional<ClientMessageData> DecodeClientMessageData(std::string_view frame,
                                                         std::string* error) {
  if (frame.empty()) {
    *error = "empty binary frame";
    return std::nullopt;
  }
  const auto opcode = static_cast<std::uint8_t>(frame[0]);
  if (opcode != kClientMessageDataOpcode) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", opcode);
    *error = std::string("unsupported binary opcode ") + hex;
    return std::nullopt;
  }
  if (frame.size() < 5) {
    *error = "binary frame of " + std::to_string(frame.size()) +
             " bytes is shorter than the 5-byte Client Message Data header";
    return std::nullopt;
  }
  ClientMessageData data;
  data.channel_id = static_cast<std::uint32_t>(GetLittleEndian(frame, 1, 4));
  data.payload = std::string(frame.substr(5));
  return data;
}

std::optional<ClientOp> ParseClientOp(std::string_view text, std::string* error) {
  const json message = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (message.is_discarded()) {
    *error = "text frame is not JSON";
    return std::nullopt;
  }
  if (!message.is_object()) {
    *error = "text frame is not a JSON object";
    return std::nullopt;
  }
  ClientOp result;
  if (!ReadString(message, "op", &result.op)) {
    *error = "message has no string field 'op'";
    return std::nullopt;
  }
  const auto list = [&](const char* key) -> const json* {
    const auto it = message.find(key);
    if (it == message.end() || !it->is_array()) {
      *error = "'" + result.op + "' needs an array '" + key + "'";
      return nullptr;
    }
    return &*it;
  };
  if (result.op == "subscribe") {
    result.kind = ClientOp::Kind::kSubscribe;
    const json* items = list("subscriptions");
    if (items == nullptr) return std::nullopt;
    for (const json& item : *items) {
      Subscription subscription;
      if (!item.is_object() || !ReadUint32(item, "id", &subscription.id) ||
          !ReadUint32(item, "channelId", &subscription.channel_id)) {
        *error = "a subscription needs unsigned 32-bit 'id' and 'channelId'";
        return std::nullopt;
      }
      result.subscriptions.push_back(subscription);
    }
  } else if (result.op == "unsubscribe" || result.op == "unadvertise") {
    const bool unsubscribe = result.op == "unsubscribe";
    result.kind = unsubscribe ? ClientOp::Kind::kUnsubscribe : ClientOp::Kind::kUnadvertise;
    const char* key = unsubscribe ? "subscriptionIds" : "channelIds";
    const json* items = list(key);
    if (items == nullptr) return std::nullopt;
    for (const json& item : *items) {
      if (!item.is_number_unsigned() || item.get<std::uint64_t>() > 0xFFFFFFFFu) {
        *error = std::string("'") + key + "' must hold unsigned 32-bit ids";
        return std::nullopt;
      }
      result.ids.push_back(static_cast<std::uint32_t>(item.get<std::uint64_t>()));
    }
  } else if (result.op == "advertise") {
    result.kind = ClientOp::Kind::kAdvertise;
    const json* items = list("channels");
    if (items == nullptr) return std::nullopt;
    for (const json& item : *items) {
      ClientChannel channel;
      if (!item.is_object() || !ReadUint32(item, "id", &channel.id) ||
          !ReadString(item, "topic", &channel.topic) ||
          !ReadString(item, "encoding", &channel.encoding)) {
        *error = "a client channel needs 'id', 'topic' and 'encoding'";
        return std::nullopt;
      }
      ReadString(item, "schemaName", &channel.schema_name);
      result.channels.push_back(std::move(channel));
    }
  }
  return result;
}

}  // namespace sortie::console
