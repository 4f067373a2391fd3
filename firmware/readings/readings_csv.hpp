// A robot's readings as the map tools' CSV (tools/lib/readings_csv.hpp reads it back): what
// every robot writes at the end, whatever its role, so a follower's or a RAND robot's
// measurements are kept too. Censored readings go in a file of their own (commap-map fit
// --censored), their rssi_dbm the cutoff they were below.
#pragma once

#include <span>
#include <string>

#include "common/result.hpp"
#include "estimation/types.hpp"

namespace commap::firmware {

inline constexpr const char* kReadingsCsvHeader = "x_src,y_src,x_dst,y_dst,rssi_dbm,walls,robot,seq";

// The header and one line per reading, in the order given (not hot code: it allocates).
std::string format_readings_csv(std::span<const estimation::Reading> readings);
// The same into `path`, atomically (a failed write leaves the old file whole).
Status write_readings_csv(const std::string& path, std::span<const estimation::Reading> readings);

}  // namespace commap::firmware
