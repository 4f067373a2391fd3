// JSON line formatting of a station (tools/lib/json.hpp), copied into a caller buffer.
#include "tools/lib/station_json.hpp"

#include <cstring>
#include <string>

#include "tools/lib/json.hpp"

namespace commap::tools {

using namespace commap::hal;
using namespace commap::hal::nl;

std::size_t format_station_json(const StationInfo& s, const PeerTable* peers, std::span<char> out) {
  if (out.empty()) return 0;
  char mac[18];
  format_mac(s.mac, mac);
  Json j = {{"mac", mac}};
  if (peers) {
    const int id = peers->robot_of(s.mac);
    if (id != kUnknownRobot) j["robot_id"] = id;
  }
  j["signal_dbm"] = s.signal_dbm ? Json(*s.signal_dbm) : Json(nullptr);
  if (s.signal_avg_dbm) j["signal_avg_dbm"] = *s.signal_avg_dbm;
  if (s.inactive_ms) j["inactive_ms"] = *s.inactive_ms;
  const std::string line = dump(j, -1);
  if (line.size() >= out.size()) {
    out[0] = '\0';
    return 0;
  }
  std::memcpy(out.data(), line.data(), line.size());
  out[line.size()] = '\0';
  return line.size();
}

}  // namespace commap::tools
