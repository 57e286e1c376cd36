#include "app/cli/mcap_writer.h"

#include <zlib.h>

#include <algorithm>

#include "base/check.h"

namespace sortie::app {

namespace {

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr std::size_t kChunkBytes = 1 << 20;

template <typename T>
void Put(std::string& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out += static_cast<char>((static_cast<std::uint64_t>(value) >> (8 * i)) & 0xff);
  }
}

void PutString(std::string& out, std::string_view text) {
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(text.size()));
  out.append(text);
}

void PutRecord(std::string& out, Opcode opcode, std::string_view content) {
  Put<std::uint8_t>(out, opcode);
  Put<std::uint64_t>(out, content.size());
  out.append(content);
}

std::uint32_t Crc32(std::string_view bytes) {
  return static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

}  // namespace

std::uint16_t McapWriter::AddSchema(std::string_view name, std::string_view encoding,
                                    std::string_view data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  schemas_.push_back({id, std::string(name), std::string(encoding), std::string(data)});
  return id;
}

std::uint16_t McapWriter::AddChannel(std::uint16_t schema_id, std::string_view topic,
                                     std::string_view message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(channels_.size());
  channels_.push_back({id, schema_id, std::string(topic), std::string(message_encoding), metadata});
  return id;
}

void McapWriter::AddMessage(std::uint16_t channel_id, std::uint64_t log_time,
                            std::string_view data) {
  SORTIE_CHECK(channel_id < channels_.size(), "McapWriter: message on an unknown channel");
  messages_.push_back({channel_id, next_sequence_[channel_id]++, log_time, std::string(data)});
}

std::string McapWriter::Finish() const {
  std::string file(kMagic, sizeof kMagic);
  {
    std::string header;
    PutString(header, "");
    PutString(header, "sortie");
    PutRecord(file, kHeader, header);
  }
  std::string schema_records, channel_records;
  for (const Schema& s : schemas_) {
    std::string r;
    Put<std::uint16_t>(r, s.id);
    PutString(r, s.name);
    PutString(r, s.encoding);
    PutString(r, s.data);
    PutRecord(schema_records, kSchema, r);
  }
  for (const Channel& c : channels_) {
    std::string r;
    Put<std::uint16_t>(r, c.id);
    Put<std::uint16_t>(r, c.schema_id);
    PutString(r, c.topic);
    PutString(r, c.encoding);
    std::string map;
    for (const auto& [key, value] : c.metadata) {
      PutString(map, key);
      PutString(map, value);
    }
    PutString(r, map);  // a map is its byte length (uint32) then its entries
    PutRecord(channel_records, kChannel, r);
  }
  file += schema_records;
  file += channel_records;

  std::vector<const Message*> sorted;
  for (const Message& m : messages_) sorted.push_back(&m);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const Message* a, const Message* b) { return a->log_time < b->log_time; });

  std::string chunk_indexes;
  std::map<std::uint16_t, std::uint64_t> counts;
  std::uint32_t chunk_count = 0;
  for (std::size_t begin = 0; begin < sorted.size();) {
    // One chunk: its records, and per channel the (time, offset in the records) of each message.
    std::string records;
    std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> index;
    const std::uint64_t start_time = sorted[begin]->log_time;
    std::uint64_t end_time = start_time;
    std::size_t end = begin;
    for (; end < sorted.size() && (end == begin || records.size() < kChunkBytes); ++end) {
      const Message& m = *sorted[end];
      index[m.channel_id].emplace_back(m.log_time, records.size());
      std::string r;
      Put<std::uint16_t>(r, m.channel_id);
      Put<std::uint32_t>(r, m.sequence);
      Put<std::uint64_t>(r, m.log_time);
      Put<std::uint64_t>(r, m.log_time);
      r += m.data;
      PutRecord(records, kMessage, r);
      end_time = std::max(end_time, m.log_time);
      ++counts[m.channel_id];
    }
    begin = end;
    ++chunk_count;
    const std::uint64_t chunk_start = file.size();
    std::string chunk;
    Put<std::uint64_t>(chunk, start_time);
    Put<std::uint64_t>(chunk, end_time);
    Put<std::uint64_t>(chunk, records.size());
    Put<std::uint32_t>(chunk, Crc32(records));
    PutString(chunk, "");  // no compression
    Put<std::uint64_t>(chunk, records.size());
    chunk += records;
    PutRecord(file, kChunk, chunk);
    const std::uint64_t chunk_length = file.size() - chunk_start;

    const std::uint64_t index_start = file.size();
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    for (const auto& [channel, entries] : index) {
      index_offsets[channel] = file.size();
      std::string r;
      Put<std::uint16_t>(r, channel);
      Put<std::uint32_t>(r, static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [time, offset] : entries) {
        Put<std::uint64_t>(r, time);
        Put<std::uint64_t>(r, offset);
      }
      PutRecord(file, kMessageIndex, r);
    }
    std::string ci;
    Put<std::uint64_t>(ci, start_time);
    Put<std::uint64_t>(ci, end_time);
    Put<std::uint64_t>(ci, chunk_start);
    Put<std::uint64_t>(ci, chunk_length);
    Put<std::uint32_t>(ci, static_cast<std::uint32_t>(index_offsets.size() * 10));
    for (const auto& [channel, offset] : index_offsets) {
      Put<std::uint16_t>(ci, channel);
      Put<std::uint64_t>(ci, offset);
    }
    Put<std::uint64_t>(ci, file.size() - index_start);
    PutString(ci, "");
    Put<std::uint64_t>(ci, records.size());  // compressed size = uncompressed: no compression
    Put<std::uint64_t>(ci, records.size());
    PutRecord(chunk_indexes, kChunkIndex, ci);
  }
  {
    std::string data_end;
    Put<std::uint32_t>(data_end, 0);
    PutRecord(file, kDataEnd, data_end);
  }

  // Summary: groups of records, each located by a Summary Offset record.
  const std::uint64_t summary_start = file.size();
  std::string statistics;
  {
    std::string r;
    Put<std::uint64_t>(r, sorted.size());
    Put<std::uint16_t>(r, static_cast<std::uint16_t>(schemas_.size()));
    Put<std::uint32_t>(r, static_cast<std::uint32_t>(channels_.size()));
    Put<std::uint32_t>(r, 0);  // attachments
    Put<std::uint32_t>(r, 0);  // metadata
    Put<std::uint32_t>(r, chunk_count);
    Put<std::uint64_t>(r, sorted.empty() ? 0 : sorted.front()->log_time);
    Put<std::uint64_t>(r, sorted.empty() ? 0 : sorted.back()->log_time);
    Put<std::uint32_t>(r, static_cast<std::uint32_t>(counts.size() * 10));
    for (const auto& [channel, count] : counts) {
      Put<std::uint16_t>(r, channel);
      Put<std::uint64_t>(r, count);
    }
    PutRecord(statistics, kStatistics, r);
  }
  std::string offsets;
  const auto group = [&](Opcode opcode, const std::string& records) {
    if (records.empty()) return;
    std::string r;
    Put<std::uint8_t>(r, opcode);
    Put<std::uint64_t>(r, file.size());
    Put<std::uint64_t>(r, records.size());
    PutRecord(offsets, kSummaryOffset, r);
    file += records;
  };
  group(kSchema, schema_records);
  group(kChannel, channel_records);
  group(kStatistics, statistics);
  group(kChunkIndex, chunk_indexes);
  const std::uint64_t summary_offset_start = file.size();
  file += offsets;

  std::string footer;
  Put<std::uint64_t>(footer, summary_start);
  Put<std::uint64_t>(footer, summary_offset_start);
  std::string crc_input = file.substr(summary_start);
  Put<std::uint8_t>(crc_input, kFooter);
  Put<std::uint64_t>(crc_input, footer.size() + 4);
  crc_input += footer;
  Put<std::uint32_t>(footer, Crc32(crc_input));
  PutRecord(file, kFooter, footer);
  file.append(kMagic, sizeof kMagic);
  return file;
}

}  // namespace sortie::app
