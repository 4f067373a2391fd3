// One station (peer) entry of an nl80211 GET_STATION reply, as parsed: MAC, signal, average
// signal, inactive time and the packet counters. Signals of 0 dBm or above are "no reading".
#pragma once

#include <cstdint>
#include <optional>

#include "hal/rssi_source.hpp"

namespace commap::hal::nl {

struct StationInfo {
  MacAddress mac{};
  std::optional<std::uint32_t> ifindex;
  std::optional<std::uint32_t> generation;
  std::optional<int> signal_dbm;      // absent, or a real reading (<= -1 dBm)
  std::optional<int> signal_avg_dbm;  // same rule
  std::optional<std::uint32_t> inactive_ms;
  std::optional<std::uint64_t> rx_bytes;  // RX_BYTES64 when present, else RX_BYTES
  std::optional<std::uint64_t> tx_bytes;
  std::optional<std::uint32_t> rx_packets;
  std::optional<std::uint32_t> tx_packets;
  std::optional<std::uint32_t> tx_retries;
  std::optional<std::uint32_t> tx_failed;
};

// The rule of ../shared/reference/nl80211.md: 0 dBm almost always means "not reported", and
// anything above -1 dBm is not a plausible received signal.
constexpr std::optional<int> usable_signal(std::int8_t raw) {
  if (raw > -1) return std::nullopt;
  return static_cast<int>(raw);
}

}  // namespace commap::hal::nl
