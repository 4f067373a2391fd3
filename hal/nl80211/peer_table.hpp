// Which robot is behind which MAC address (from the robot's config), and the text form of a
// MAC ("aa:bb:cc:dd:ee:ff"). Fixed capacity; lookups never allocate.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

#include "common/capacities.hpp"
#include "common/fixed_vector.hpp"
#include "hal/rssi_source.hpp"

namespace commap::hal {

// As many as one station dump lists (common/capacities.hpp).
inline constexpr std::size_t kMaxPeers = capacity::kMaxStations;

// Parses six hex pairs separated by ':' (case-insensitive); std::nullopt otherwise.
std::optional<MacAddress> parse_mac(std::string_view text);
// Writes "aa:bb:cc:dd:ee:ff" and a NUL into out (18 bytes).
void format_mac(const MacAddress& mac, char (&out)[18]);

class PeerTable {
 public:
  // False when the table is full or the MAC is already listed (a config error to report).
  bool add(const MacAddress& mac, int robot_id);
  int robot_of(const MacAddress& mac) const;  // kUnknownRobot when not listed
  std::optional<MacAddress> mac_of(int robot_id) const;
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    MacAddress mac;
    int robot_id;
  };
  FixedVector<Entry, kMaxPeers> entries_;
};

}  // namespace commap::hal
