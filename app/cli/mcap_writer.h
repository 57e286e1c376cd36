// McapWriter: an MCAP file (https://mcap.dev/spec, major version 0), written from the
// specification for `sortie export` (no C++ MCAP library in Debian). Messages are collected, then
// Finish() writes, in this order:
//   magic, Header (profile "", library "sortie"), the Data section — every Schema and Channel,
//   then the messages sorted by log time in uncompressed Chunks of about 1 MiB, each followed by
//   its Message Index records — DataEnd, the Summary section (Schemas, Channels, Statistics, Chunk
//   Indexes), the Summary Offset section, Footer and magic.
// CRCs are CRC-32 (zlib's): each chunk's uncompressed records and the summary (from its start
// through the footer's summary_offset_start); the data section CRC is 0 ("not computed").
// Integers are little-endian; strings are uint32 length + UTF-8 bytes.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace sortie::app {

class McapWriter {
 public:
  // Returns the schema id (1, 2, ...). `encoding` e.g. "jsonschema"; `data` the schema text.
  std::uint16_t AddSchema(std::string_view name, std::string_view encoding, std::string_view data);
  // Returns the channel id (0, 1, ...). `schema_id` 0: no schema.
  std::uint16_t AddChannel(std::uint16_t schema_id, std::string_view topic,
                           std::string_view message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  // Times in nanoseconds; publish time = log time. Sequence numbers count per channel from 0.
  void AddMessage(std::uint16_t channel_id, std::uint64_t log_time, std::string_view data);

  // The whole file.
  std::string Finish() const;

  std::size_t message_count() const { return messages_.size(); }

 private:
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t id, schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
  };
  struct Message {
    std::uint16_t channel_id;
    std::uint32_t sequence;
    std::uint64_t log_time;
    std::string data;
  };
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<Message> messages_;
  std::map<std::uint16_t, std::uint32_t> next_sequence_;
};

}  // namespace sortie::app
