// IEEE 802.3 CRC-32 (as zlib's crc32(): reflected polynomial 0xEDB88320, initial value and final
// xor 0xFFFFFFFF), the checksum of the .cmap map file and the external pose datagram. zlib does
// the work; it allocates nothing and is table-driven.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <span>

namespace commap {

inline std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  return static_cast<std::uint32_t>(::crc32_z(0UL, bytes.data(), bytes.size()));
}

}  // namespace commap
