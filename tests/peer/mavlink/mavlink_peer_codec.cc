// sortie's MAVLink codec on stdin/stdout, for the node-mavlink conformance script
// (conformance.js). One request per line, one answer per line:
//
//   mavlink_peer_codec describe
//     prints the message table: "NAME ID CRC_EXTRA MIN_LEN MAX_LEN field:type:count:base|ext ..."
//   mavlink_peer_codec encode
//     reads "NAME SEQ SYSID COMPID SIGN field=value ..." (SIGN is "-" or LINK:TIMESTAMP:KEYHEX),
//     prints the frame as hex
//   mavlink_peer_codec decode
//     reads "FRAMEHEX [KEYHEX]", prints
//     "NAME SEQ SYSID COMPID VERSION SIGNED LINK TIMESTAMP PAYLOAD_LEN field=value ..."
//
// Values: integers in decimal, floats as %.9g (exact for float32), arrays comma-separated, char
// arrays as hex of the bytes before the first NUL. A line that cannot be handled answers
// "ERROR reason"; the process exits 2 on a usage error.
#include <charconv>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "hw/mavlink/codec.h"

namespace mavlink = sortie::hw::mavlink;

namespace {

std::string Hex(std::span<const std::uint8_t> bytes) {
  static const char* digits = "0123456789abcdef";
  std::string text;
  for (std::uint8_t b : bytes) {
    text += digits[b >> 4];
    text += digits[b & 15];
  }
  return text;
}

bool FromHex(std::string_view text, std::vector<std::uint8_t>* out) {
  if (text.size() % 2 != 0) return false;
  out->clear();
  for (std::size_t i = 0; i < text.size(); i += 2) {
    unsigned value = 0;
    const auto r = std::from_chars(text.data() + i, text.data() + i + 2, value, 16);
    if (r.ec != std::errc() || r.ptr != text.data() + i + 2) return false;
    out->push_back(static_cast<std::uint8_t>(value));
  }
  return true;
}

template <typename Element>
std::string FormatElement(Element value) {
  if constexpr (std::is_floating_point_v<Element>) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.9g", static_cast<double>(value));
    return buffer;
  } else {
    return std::to_string(
        static_cast<std::conditional_t<std::is_signed_v<Element>, long long, unsigned long long>>(
            value));
  }
}

template <typename Element>
bool ParseElement(std::string_view text, Element* value) {
  if constexpr (std::is_floating_point_v<Element>) {
    try {
      *value = static_cast<Element>(std::stod(std::string(text)));
      return true;
    } catch (...) {
      return false;
    }
  } else {
    const auto r = std::from_chars(text.data(), text.data() + text.size(), *value);
    return r.ec == std::errc() && r.ptr == text.data() + text.size();
  }
}

template <typename Value>
std::string FormatValue(const Value& value) {
  using Shape = mavlink::FieldShape<Value>;
  if constexpr (Shape::kCount == 1) {
    return FormatElement(value);
  } else if constexpr (std::is_same_v<typename Shape::Element, char>) {
    std::vector<std::uint8_t> bytes;
    for (char c : value) {
      if (c == '\0') break;
      bytes.push_back(static_cast<std::uint8_t>(c));
    }
    return "hex:" + Hex(bytes);
  } else {
    std::string text;
    for (std::size_t i = 0; i < Shape::kCount; ++i) {
      if (i) text += ',';
      text += FormatElement(value[i]);
    }
    return text;
  }
}

template <typename Value>
bool ParseValue(std::string_view text, Value* value) {
  using Shape = mavlink::FieldShape<Value>;
  if constexpr (Shape::kCount == 1) {
    return ParseElement(text, value);
  } else if constexpr (std::is_same_v<typename Shape::Element, char>) {
    std::vector<std::uint8_t> bytes;
    if (text.substr(0, 4) != "hex:" || !FromHex(text.substr(4), &bytes) ||
        bytes.size() > Shape::kCount) {
      return false;
    }
    value->fill('\0');
    for (std::size_t i = 0; i < bytes.size(); ++i) (*value)[i] = static_cast<char>(bytes[i]);
    return true;
  } else {
    std::size_t index = 0;
    while (!text.empty()) {
      const std::size_t comma = text.find(',');
      if (index >= Shape::kCount || !ParseElement(text.substr(0, comma), &(*value)[index])) {
        return false;
      }
      ++index;
      if (comma == std::string_view::npos) break;
      text.remove_prefix(comma + 1);
    }
    return index == Shape::kCount;
  }
}

template <typename Message>
std::string FormatFields(const Message& message) {
  std::string text;
  mavlink::ForEachFieldSpec<Message>([&](const auto& field) {
    text += ' ';
    text += field.name;
    text += '=';
    text += FormatValue(message.*field.member);
  });
  return text;
}

template <typename Message>
bool SetField(Message& message, std::string_view name, std::string_view value) {
  bool found = false;
  bool ok = false;
  mavlink::ForEachFieldSpec<Message>([&](const auto& field) {
    if (field.name != name) return;
    found = true;
    ok = ParseValue(value, &(message.*field.member));
  });
  return found && ok;
}

template <typename Message>
void Describe() {
  std::cout << Message::kName << ' ' << Message::kId << ' ' << int{Message::kCrcExtra} << ' '
            << mavlink::MinPayloadLength<Message>() << ' ' << mavlink::MaxPayloadLength<Message>();
  mavlink::ForEachFieldSpec<Message>([&](const auto& field) {
    using Value = std::remove_cvref_t<decltype(std::declval<Message>().*field.member)>;
    using Shape = mavlink::FieldShape<Value>;
    std::cout << ' ' << field.name << ':' << mavlink::MavlinkTypeName<typename Shape::Element>()
              << ':' << Shape::kCount << ':' << (field.extension ? "ext" : "base");
  });
  std::cout << '\n';
}

template <typename... Messages>
void DescribeAll(mavlink::MessageList<Messages...>) {
  (Describe<Messages>(), ...);
}

// Calls f(Message{}) for the message called `name`; false when there is none.
template <typename F, typename... Messages>
bool WithMessage(std::string_view name, mavlink::MessageList<Messages...>, F&& f) {
  bool found = false;
  ((name == Messages::kName ? (found = true, f(Messages{}), 0) : 0), ...);
  return found;
}

std::string Encode(const std::string& line) {
  std::istringstream in(line);
  std::string name, sign;
  unsigned seq = 0, sys = 0, comp = 0;
  if (!(in >> name >> seq >> sys >> comp >> sign)) return "ERROR malformed request";
  std::vector<std::string> assignments;
  for (std::string token; in >> token;) assignments.push_back(token);
  mavlink::SignatureParameters signing;
  bool is_signed = false;
  if (sign != "-") {
    const std::size_t a = sign.find(':');
    const std::size_t b = sign.find(':', a + 1);
    std::vector<std::uint8_t> key;
    if (a == std::string::npos || b == std::string::npos || !FromHex(sign.substr(b + 1), &key) ||
        key.size() != 32) {
      return "ERROR malformed signing parameters";
    }
    signing.link_id = static_cast<std::uint8_t>(std::stoul(sign.substr(0, a)));
    signing.timestamp = std::stoull(sign.substr(a + 1, b - a - 1));
    std::copy(key.begin(), key.end(), signing.key.begin());
    is_signed = true;
  }
  std::string answer;
  const bool known = WithMessage(name, mavlink::SortieMessages{}, [&](auto message) {
    for (const std::string& assignment : assignments) {
      const std::size_t eq = assignment.find('=');
      if (eq == std::string::npos || !SetField(message, std::string_view(assignment).substr(0, eq),
                                               std::string_view(assignment).substr(eq + 1))) {
        answer = "ERROR bad field " + assignment;
        return;
      }
    }
    const mavlink::FrameHeader header{static_cast<std::uint8_t>(seq),
                                      static_cast<std::uint8_t>(sys),
                                      static_cast<std::uint8_t>(comp), 0};
    answer = Hex(mavlink::EncodeMessage(message, header, is_signed ? &signing : nullptr));
  });
  return known ? answer : "ERROR unknown message " + name;
}

std::string Decode(const std::string& line) {
  std::istringstream in(line);
  std::string frame_hex, key_hex;
  in >> frame_hex >> key_hex;
  std::vector<std::uint8_t> bytes, key;
  if (!FromHex(frame_hex, &bytes)) return "ERROR frame is not hex";
  mavlink::ParserConfig config;
  if (!key_hex.empty()) {
    if (!FromHex(key_hex, &key) || key.size() != 32) return "ERROR key is not 32 hex bytes";
    mavlink::SecretKey secret;
    std::copy(key.begin(), key.end(), secret.begin());
    config.key = secret;
    config.require_signature = true;
  }
  mavlink::FrameParser parser(config);
  std::string answer;
  int frames = 0;
  parser.Feed(bytes, [&](const mavlink::Frame& frame) {
    ++frames;
    const auto message = mavlink::DecodeMessage(frame);
    std::visit(
        [&](const auto& m) {
          using M = std::remove_cvref_t<decltype(m)>;
          answer = std::string(M::kName) + ' ' + std::to_string(frame.header.sequence) + ' ' +
                   std::to_string(frame.header.system_id) + ' ' +
                   std::to_string(frame.header.component_id) + ' ' + std::to_string(frame.version) +
                   ' ' + (frame.is_signed ? "1" : "0") + ' ' + std::to_string(frame.link_id) + ' ' +
                   std::to_string(frame.timestamp) + ' ' + std::to_string(frame.payload_length) +
                   FormatFields(m);
        },
        *message);
  });
  if (frames != 1) {
    const auto& s = parser.statistics();
    return "ERROR " + std::to_string(frames) + " frames (crc " + std::to_string(s.crc_errors) +
           ", signature " + std::to_string(s.signature_errors) + ", unsigned " +
           std::to_string(s.unsigned_rejected) + ", unknown " + std::to_string(s.unknown_messages) +
           ", buffered " + std::to_string(parser.buffered()) + ")";
  }
  return answer;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 2 ? argv[1] : "";
  if (mode == "describe") {
    DescribeAll(mavlink::SortieMessages{});
    return 0;
  }
  if (mode != "encode" && mode != "decode") {
    std::cerr << "usage: mavlink_peer_codec describe|encode|decode (requests on stdin)\n";
    return 2;
  }
  for (std::string line; std::getline(std::cin, line);) {
    if (line.empty()) continue;
    std::cout << (mode == "encode" ? Encode(line) : Decode(line)) << '\n';
  }
  return 0;
}
