// The constants of the MCAP format (mcap.dev/spec) that its reader (ros/mcap_bag.cc) and its
// writer (ros/mcap_writer.cc) share: the magic and the record opcodes.
#pragma once

#include <cstdint>

namespace mvf::mcap {

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06, kMessageIndex = 0x07,
  kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

}  // namespace mvf::mcap
