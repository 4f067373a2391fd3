// The RSSI source interface: per-peer WiFi signal in dBm with its age, as the card saw it.
// Implemented by the nl80211 station reader (hal/nl80211/) and the simulator's fake
// (hal/fake/fake_rssi.hpp); the firmware turns readings into communication-map samples.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "hal/clock.hpp"

namespace commap::hal {

using MacAddress = std::array<std::uint8_t, 6>;

// Robot id of a peer the config table does not know.
inline constexpr int kUnknownRobot = -1;

struct RssiReading {
  MacAddress mac{};
  int robot_id = kUnknownRobot;          // from the config's MAC table
  double signal_dbm = 0.0;               // last received frame; always a real reading (<= -1 dBm)
  std::optional<double> signal_avg_dbm;  // driver's moving average, when it reports one
  Nanos age = 0;                         // how old the signal is (nl80211: INACTIVE_TIME)
  Nanos stamp = 0;                       // clock time of the poll that produced it
};

// What a source that reads datagrams of its own (a socket: the signal feed's UDP, nl80211's
// netlink replies) dropped before a reading came of them, by layer, for the report's `rssi:` line.
struct RssiSourceDrops {
  std::uint64_t accepted = 0;    // datagrams taken
  std::uint64_t queue_full = 0;  // dropped by the kernel, the socket's receive queue full (SO_RXQ_OVFL)
  std::uint64_t malformed = 0;   // refused: not the format (size, magic, version, count, checksum, values)
  std::uint64_t truncated = 0;   // longer than the largest the format allows (MSG_TRUNC)
  std::uint64_t table_full = 0;  // entries for more peers than the source's table holds
  std::uint64_t errors = 0;      // socket errors
};

class RssiSource {
 public:
  virtual ~RssiSource() = default;
  // Reads every peer the radio currently hears into out (at most out.size()) and returns how
  // many were written; peers without a usable signal are left out. Never allocates. Returns
  // std::nullopt when the source failed this time (its counters and last error say why).
  virtual std::optional<std::size_t> poll(std::span<RssiReading> out) = 0;
  // Asks for one peer (several drivers omit stations from a dump but answer for one MAC).
  // std::nullopt when the peer is not heard or has no usable signal, or on failure.
  virtual std::optional<RssiReading> query(const MacAddress& mac) = 0;
  // Its drops so far. A source with no datagrams of its own (the simulator's medium-backed fake,
  // whose radio counts its own) has none: all zero.
  virtual RssiSourceDrops drops() const { return {}; }
};

}  // namespace commap::hal
