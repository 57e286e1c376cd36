#include "hw/dynamixel/protocol.h"

#include <algorithm>
#include <array>

namespace sortie::hw::dynamixel {
namespace {

constexpr std::array<std::uint8_t, 4> kHeader = {0xFF, 0xFF, 0xFD, 0x00};

// Entry i: the CRC register after shifting byte i through a zero register, MSB first.
constexpr std::array<std::uint16_t, 256> MakeCrcTable() {
  std::array<std::uint16_t, 256> table{};
  for (int i = 0; i < 256; ++i) {
    std::uint16_t crc = static_cast<std::uint16_t>(i << 8);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000) != 0 ? static_cast<std::uint16_t>((crc << 1) ^ 0x8005)
                                : static_cast<std::uint16_t>(crc << 1);
    }
    table[static_cast<std::size_t>(i)] = crc;
  }
  return table;
}
constexpr std::array<std::uint16_t, 256> kCrcTable = MakeCrcTable();
static_assert(kCrcTable[1] == 0x8005 && kCrcTable[2] == 0x800F && kCrcTable[255] == 0x0202);

void AppendLittleEndian(Bytes& out, std::uint32_t value, int size) {
  for (int i = 0; i < size; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

}  // namespace

std::string_view ToString(StatusError error) {
  switch (error) {
    case StatusError::kNone:
      return "none";
    case StatusError::kResultFail:
      return "result fail";
    case StatusError::kInstructionError:
      return "instruction error";
    case StatusError::kCrcError:
      return "CRC error";
    case StatusError::kDataRangeError:
      return "data range error";
    case StatusError::kDataLengthError:
      return "data length error";
    case StatusError::kDataLimitError:
      return "data limit error";
    case StatusError::kAccessError:
      return "access error";
  }
  return "unknown error";
}

std::uint16_t Crc16(std::span<const std::uint8_t> data, std::uint16_t crc) {
  for (std::uint8_t byte : data) {
    const std::size_t index = ((crc >> 8) ^ byte) & 0xFF;
    crc = static_cast<std::uint16_t>((crc << 8) ^ kCrcTable[index]);
  }
  return crc;
}

Bytes Stuff(std::span<const std::uint8_t> payload) {
  Bytes out;
  out.reserve(payload.size() + payload.size() / 3);
  for (std::size_t i = 0; i < payload.size(); ++i) {
    out.push_back(payload[i]);
    if (i >= 2 && payload[i] == 0xFD && payload[i - 1] == 0xFF && payload[i - 2] == 0xFF) {
      out.push_back(0xFD);
    }
  }
  return out;
}

Bytes Unstuff(std::span<const std::uint8_t> payload) {
  Bytes out;
  out.reserve(payload.size());
  for (std::size_t i = 0; i < payload.size(); ++i) {
    out.push_back(payload[i]);
    if (i >= 2 && i + 1 < payload.size() && payload[i] == 0xFD && payload[i - 1] == 0xFF &&
        payload[i - 2] == 0xFF && payload[i + 1] == 0xFD) {
      ++i;  // drop the stuffing byte
    }
  }
  return out;
}

Bytes EncodePacket(std::uint8_t id, std::uint8_t instruction,
                   std::span<const std::uint8_t> parameters) {
  Bytes payload;
  payload.reserve(parameters.size() + 1);
  payload.push_back(instruction);
  payload.insert(payload.end(), parameters.begin(), parameters.end());
  const Bytes stuffed = Stuff(payload);
  const std::size_t length = stuffed.size() + 2;
  Bytes packet(kHeader.begin(), kHeader.end());
  packet.push_back(id);
  AppendLittleEndian(packet, static_cast<std::uint32_t>(length), 2);
  packet.insert(packet.end(), stuffed.begin(), stuffed.end());
  AppendLittleEndian(packet, Crc16(packet), 2);
  return packet;
}

Bytes EncodeInstruction(std::uint8_t id, Instruction instruction,
                        std::span<const std::uint8_t> parameters) {
  return EncodePacket(id, static_cast<std::uint8_t>(instruction), parameters);
}

Bytes EncodeStatus(std::uint8_t id, std::uint8_t error, std::span<const std::uint8_t> data) {
  Bytes parameters;
  parameters.reserve(data.size() + 1);
  parameters.push_back(error);
  parameters.insert(parameters.end(), data.begin(), data.end());
  return EncodePacket(id, static_cast<std::uint8_t>(Instruction::kStatus), parameters);
}

Bytes ReadParameters(std::uint16_t address, std::uint16_t size) {
  Bytes out;
  AppendLittleEndian(out, address, 2);
  AppendLittleEndian(out, size, 2);
  return out;
}

Bytes WriteParameters(std::uint16_t address, std::span<const std::uint8_t> data) {
  Bytes out;
  AppendLittleEndian(out, address, 2);
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

Bytes SyncReadParameters(std::uint16_t address, std::uint16_t size,
                         std::span<const std::uint8_t> ids) {
  Bytes out = ReadParameters(address, size);
  out.insert(out.end(), ids.begin(), ids.end());
  return out;
}

Bytes SyncWriteParameters(std::uint16_t address, std::uint16_t size,
                          std::span<const SyncWriteItem> items) {
  Bytes out = ReadParameters(address, size);
  for (const SyncWriteItem& item : items) {
    out.push_back(item.id);
    out.insert(out.end(), item.data.begin(), item.data.end());
  }
  return out;
}

Bytes LittleEndian(std::uint32_t value, int size) {
  Bytes out;
  AppendLittleEndian(out, value, size);
  return out;
}

std::uint32_t FromLittleEndian(std::span<const std::uint8_t> bytes) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < bytes.size() && i < 4; ++i) {
    value |= static_cast<std::uint32_t>(bytes[i]) << (8 * i);
  }
  return value;
}

void PacketReceiver::Feed(std::span<const std::uint8_t> bytes) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

PacketReceiver::Result PacketReceiver::Next() {
  while (true) {
    const auto header = std::search(buffer_.begin(), buffer_.end(), kHeader.begin(), kHeader.end());
    if (header == buffer_.end()) {
      // Keep a possible partial header at the end (up to 3 bytes).
      const std::size_t keep = std::min<std::size_t>(buffer_.size(), kHeader.size() - 1);
      buffer_.erase(buffer_.begin(), buffer_.end() - static_cast<std::ptrdiff_t>(keep));
      return {};
    }
    buffer_.erase(buffer_.begin(), header);
    if (buffer_.size() < 7) return {};
    const std::size_t length = buffer_[5] | (static_cast<std::size_t>(buffer_[6]) << 8);
    if (length < 3 || length > kMaxPacketLength) {
      buffer_.erase(buffer_.begin(), buffer_.begin() + 1);  // resynchronise past this header
      Result malformed;
      malformed.event = Event::kMalformed;
      return malformed;
    }
    const std::size_t total = 7 + length;
    if (buffer_.size() < total) return {};
    Result result;
    result.packet.id = buffer_[4];
    const std::span<const std::uint8_t> covered(buffer_.data(), total - 2);
    const std::uint16_t received =
        static_cast<std::uint16_t>(buffer_[total - 2] | (buffer_[total - 1] << 8));
    if (Crc16(covered) != received) {
      buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(total));
      result.event = Event::kCrcMismatch;
      return result;
    }
    const Bytes payload = Unstuff(std::span<const std::uint8_t>(buffer_.data() + 7, length - 2));
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(total));
    result.packet.instruction = payload[0];
    std::size_t first_parameter = 1;
    if (result.packet.is_status()) {
      if (payload.size() < 2) {
        result.event = Event::kMalformed;
        return result;
      }
      result.packet.error = payload[1];
      first_parameter = 2;
    }
    result.packet.parameters.assign(payload.begin() + static_cast<std::ptrdiff_t>(first_parameter),
                                    payload.end());
    result.event = Event::kPacket;
    return result;
  }
}

}  // namespace sortie::hw::dynamixel
