// DYNAMIXEL Protocol 2.0 packets (ROBOTIS e-Manual, "Protocol 2.0"): framing, CRC-16, byte
// stuffing, instruction packets and status packets.
//
// Wire format of every packet:
//   FF FF FD 00 | ID | LEN_L LEN_H | INST | PARAM... | CRC_L CRC_H
// LEN counts INST, the (stuffed) parameters and the two CRC bytes. Stuffing: inside INST..PARAM,
// every occurrence of FF FF FD gets an extra FD after it, so that no header appears mid-packet;
// LEN and the CRC are computed over the stuffed bytes. The CRC is CRC-16 with polynomial 0x8005,
// initial value 0, no reflection, over every byte from the first FF to the last parameter.
// Status packets carry INST 0x55, then an error byte (bit 7 the alert bit: the device has a
// hardware error to read from its control table; bits 0-6 the processing error number), then the
// read data. All multi-byte values are little-endian.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace sortie::hw::dynamixel {

using Bytes = std::vector<std::uint8_t>;

inline constexpr std::uint8_t kBroadcastId = 0xFE;
inline constexpr std::uint8_t kMaxDeviceId = 0xFC;  // 0..252; 253 and 255 are never IDs

enum class Instruction : std::uint8_t {
  kPing = 0x01,
  kRead = 0x02,
  kWrite = 0x03,
  kRegWrite = 0x04,
  kAction = 0x05,
  kFactoryReset = 0x06,
  kReboot = 0x08,
  kClear = 0x10,
  kStatus = 0x55,
  kSyncRead = 0x82,
  kSyncWrite = 0x83,
  kBulkRead = 0x92,
  kBulkWrite = 0x93,
};

// The error number in bits 0-6 of a status packet's error byte.
enum class StatusError : std::uint8_t {
  kNone = 0x00,
  kResultFail = 0x01,
  kInstructionError = 0x02,
  kCrcError = 0x03,
  kDataRangeError = 0x04,
  kDataLengthError = 0x05,
  kDataLimitError = 0x06,
  kAccessError = 0x07,
};
inline constexpr std::uint8_t kAlertBit = 0x80;
std::string_view ToString(StatusError error);

// CRC-16 (polynomial 0x8005) of `data`, continuing from `crc`, by the 256-entry table that the
// specification's CRC page uses (computed here from the polynomial at compile time).
std::uint16_t Crc16(std::span<const std::uint8_t> data, std::uint16_t crc = 0);

// Adds the stuffing byte after each FF FF FD in `payload` (INST..PARAM), and removes it again.
Bytes Stuff(std::span<const std::uint8_t> payload);
Bytes Unstuff(std::span<const std::uint8_t> payload);

// A complete packet for `id` (header, length, stuffed instruction and parameters, CRC).
Bytes EncodePacket(std::uint8_t id, std::uint8_t instruction,
                   std::span<const std::uint8_t> parameters);
Bytes EncodeInstruction(std::uint8_t id, Instruction instruction,
                        std::span<const std::uint8_t> parameters);
// A status packet: instruction 0x55, `error` byte, then `data`.
Bytes EncodeStatus(std::uint8_t id, std::uint8_t error, std::span<const std::uint8_t> data);

// Parameter blocks of the instructions the driver sends (addresses and sizes in bytes).
Bytes ReadParameters(std::uint16_t address, std::uint16_t size);
Bytes WriteParameters(std::uint16_t address, std::span<const std::uint8_t> data);
Bytes SyncReadParameters(std::uint16_t address, std::uint16_t size,
                         std::span<const std::uint8_t> ids);
struct SyncWriteItem {
  std::uint8_t id = 0;
  Bytes data;  // exactly `size` bytes
};
Bytes SyncWriteParameters(std::uint16_t address, std::uint16_t size,
                          std::span<const SyncWriteItem> items);

// Little-endian helpers for control-table values.
Bytes LittleEndian(std::uint32_t value, int size);
std::uint32_t FromLittleEndian(std::span<const std::uint8_t> bytes);

// One packet as received, with its parameters unstuffed. For a status packet `instruction` is
// 0x55, `error` the error byte and `parameters` the data after it.
struct Packet {
  std::uint8_t id = 0;
  std::uint8_t instruction = 0;
  std::uint8_t error = 0;  // status packets only
  Bytes parameters;

  bool is_status() const { return instruction == static_cast<std::uint8_t>(Instruction::kStatus); }
  bool alert() const { return (error & kAlertBit) != 0; }
  StatusError status_error() const { return static_cast<StatusError>(error & 0x7F); }
};

// An incremental receiver (the specification's reception order): finds a header, skipping
// anything before it; reads LEN bytes; checks the CRC over the stuffed bytes; unstuffs.
// Bounded memory: a length field above kMaxPacketLength is a framing error and the receiver
// resynchronises on the next header.
class PacketReceiver {
 public:
  static constexpr std::size_t kMaxPacketLength = 1024;

  enum class Event { kNone, kPacket, kCrcMismatch, kMalformed };
  struct Result {
    Event event = Event::kNone;
    Packet packet;  // kPacket; for kCrcMismatch the header fields (id) are filled
  };

  void Feed(std::span<const std::uint8_t> bytes);
  // The next complete packet or framing error, kNone when more bytes are needed.
  Result Next();
  void Clear() { buffer_.clear(); }
  std::size_t buffered() const { return buffer_.size(); }

 private:
  Bytes buffer_;
};

}  // namespace sortie::hw::dynamixel
