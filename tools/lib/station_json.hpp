// One JSON line per station, as commap-rssi prints it:
//   {"mac":"aa:bb:cc:dd:ee:ff","signal_dbm":-61,"signal_avg_dbm":-60,"inactive_ms":120}
// "signal_dbm" is null when the station has no usable signal (0 dBm or above, or absent);
// "signal_avg_dbm" and "inactive_ms" are left out when the driver does not report them;
// "robot_id" is added when the peer table knows the MAC.
#pragma once

#include <cstddef>
#include <span>

#include "hal/nl80211/peer_table.hpp"
#include "hal/nl80211/station_info.hpp"

namespace commap::tools {

using hal::PeerTable;
using hal::nl::StationInfo;

// Writes the line (no newline) and a NUL into out; returns its length (0 if out is too small).
std::size_t format_station_json(const StationInfo& s, const PeerTable* peers, std::span<char> out);

}  // namespace commap::tools
