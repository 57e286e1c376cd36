// libFuzzer harness over the DYNAMIXEL Protocol 2.0 receiver (hw/dynamixel/protocol.h): any bytes,
// fed in chunks, must give packets, CRC mismatches or framing errors without crashing or growing
// the buffer without bound; every packet received re-encodes to bytes that decode to itself; and
// stuffing round-trips.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "hw/dynamixel/protocol.h"

using namespace sortie::hw::dynamixel;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  if (Unstuff(Stuff(input)) != Bytes(input.begin(), input.end())) std::abort();
  PacketReceiver receiver;
  const std::size_t chunk = size > 0 ? 1 + data[0] % 17 : 1;
  for (std::size_t offset = 0; offset < size; offset += chunk) {
    receiver.Feed(input.subspan(offset, std::min(chunk, size - offset)));
    while (true) {
      const PacketReceiver::Result result = receiver.Next();
      if (result.event == PacketReceiver::Event::kNone) break;
      if (result.event != PacketReceiver::Event::kPacket) continue;
      const Packet& packet = result.packet;
      const Bytes again = packet.is_status()
                              ? EncodeStatus(packet.id, packet.error, packet.parameters)
                              : EncodePacket(packet.id, packet.instruction, packet.parameters);
      PacketReceiver check;
      check.Feed(again);
      const PacketReceiver::Result decoded = check.Next();
      if (decoded.event != PacketReceiver::Event::kPacket ||
          decoded.packet.parameters != packet.parameters || decoded.packet.id != packet.id) {
        std::abort();
      }
    }
    if (receiver.buffered() > PacketReceiver::kMaxPacketLength + 7 + chunk) std::abort();
  }
  return 0;
}
