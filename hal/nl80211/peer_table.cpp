// MAC parsing/formatting and the MAC -> robot id table.
#include "hal/nl80211/peer_table.hpp"
#include "common/hex_digit.hpp"

#include <cstdio>

namespace commap::hal {
std::optional<MacAddress> parse_mac(std::string_view text) {
  if (text.size() != 17) return std::nullopt;
  MacAddress mac{};
  for (std::size_t i = 0; i < 6; ++i) {
    const int hi = commap::hex_digit(text[3 * i]);
    const int lo = commap::hex_digit(text[3 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    if (i < 5 && text[3 * i + 2] != ':') return std::nullopt;
    mac[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return mac;
}

void format_mac(const MacAddress& mac, char (&out)[18]) {
  std::snprintf(out, sizeof out, "%02x:%02x:%02x:%02x:%02x:%02x", mac[0], mac[1], mac[2], mac[3],
                mac[4], mac[5]);
}

bool PeerTable::add(const MacAddress& mac, int robot_id) {
  if (robot_of(mac) != kUnknownRobot) return false;
  return entries_.push_back(Entry{mac, robot_id});
}

int PeerTable::robot_of(const MacAddress& mac) const {
  for (const Entry& e : entries_)
    if (e.mac == mac) return e.robot_id;
  return kUnknownRobot;
}

std::optional<MacAddress> PeerTable::mac_of(int robot_id) const {
  for (const Entry& e : entries_)
    if (e.robot_id == robot_id) return e.mac;
  return std::nullopt;
}

}  // namespace commap::hal
