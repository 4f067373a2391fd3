// Byte-level helpers for netlink: host-order integer loads and stores through memcpy (netlink is
// host byte order; buffers from recv() or a fuzzer need not be aligned) and the 4-byte rounding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace commap::hal::nl {

inline constexpr std::size_t kNlMsgHdrLen = 16;   // struct nlmsghdr
inline constexpr std::size_t kGenlHdrLen = 4;     // struct genlmsghdr
inline constexpr std::size_t kNlAttrHdrLen = 4;   // struct nlattr
inline constexpr std::uint16_t kNlaTypeMask = 0x3fff;  // clears NLA_F_NESTED and NLA_F_NET_BYTEORDER
inline constexpr std::uint16_t kNlaNestedFlag = 0x8000;

constexpr std::size_t align4(std::size_t n) { return (n + 3u) & ~std::size_t{3}; }

template <typename T>
inline T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <typename T>
inline void store(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof v);
}

}  // namespace commap::hal::nl
