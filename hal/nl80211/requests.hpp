// The three requests the nl80211 reader sends, built into a caller-owned buffer. Each returns
// the message length, or 0 when the buffer is too small.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/rssi_source.hpp"

namespace commap::hal::nl {

// Room for any of the requests below.
inline constexpr std::size_t kMaxRequestBytes = 64;

// CTRL_CMD_GETFAMILY to GENL_ID_CTRL with CTRL_ATTR_FAMILY_NAME = "nl80211".
std::size_t build_get_family(std::span<std::uint8_t> buf, std::uint32_t seq);
// NL80211_CMD_GET_STATION, NLM_F_REQUEST | NLM_F_DUMP, NL80211_ATTR_IFINDEX.
std::size_t build_station_dump(std::span<std::uint8_t> buf, std::uint16_t family,
                               std::uint32_t seq, std::uint32_t ifindex);
// NL80211_CMD_GET_STATION for one peer: NL80211_ATTR_IFINDEX and NL80211_ATTR_MAC.
std::size_t build_station_get(std::span<std::uint8_t> buf, std::uint16_t family,
                              std::uint32_t seq, std::uint32_t ifindex, const MacAddress& mac);

}  // namespace commap::hal::nl
