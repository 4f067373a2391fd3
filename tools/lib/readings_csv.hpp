// Parser of the map tools' CSV files (not hot code; it allocates):
//  - readings: a header naming x_src, y_src, x_dst, y_dst, rssi_dbm (any order; optional robot
//    and seq columns give the reading's id; other named columns are ignored), then one reading
//    per line;
//  - pairs: the first four columns are x_src, y_src, x_dst, y_dst (a header line is optional);
//    further columns (such as a measured rssi_dbm) are ignored, so a readings file can be scored;
//  - either kind: an optional column truth_dbm (named in the header) is read too: the noiseless
//    true mean of a simulated pair (commap-world sample --truth, --truth-pairs), for scoring. It
//    is a model's value, not a reading, so it may lie below what a radio decodes: it must be
//    within -300..50 dBm.
// Every bad row is an error with its line number (wrong field count, a field that is not a
// number, NaN or infinite values, a position beyond +-1e5 m or a signal outside -120..0 dBm,
// common/physical_limits.hpp); nothing is dropped silently. Empty lines are skipped. A UTF-8
// byte order mark and double quotes around header names (as spreadsheets write them) are
// accepted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "estimation/types.hpp"

namespace commap::tools {

using estimation::LocationPair;

enum class CsvKind { kReadings, kPairs };

inline constexpr double kMinTruthDbm = -300.0;
inline constexpr double kMaxTruthDbm = 50.0;

struct CsvRow {
  LocationPair pair;        // walls = 0: the caller counts them in its map
  double rssi_dbm = 0.0;    // readings only
  bool has_truth = false;   // a truth_dbm column is present
  double truth_dbm = 0.0;
  bool has_id = false;      // robot and seq columns present
  std::uint16_t robot = 0;
  std::uint32_t seq = 0;
  std::size_t line = 0;     // 1-based line number in the file
};

struct CsvParse {
  std::vector<CsvRow> rows;
  std::vector<std::string> errors;  // the first max_messages, "line N: ..."
  std::size_t error_count = 0;      // all of them (a row can have several)
  std::size_t bad_rows = 0;         // lines with at least one error (the header counts; an empty file has none)
  bool ok() const { return error_count == 0; }
};

CsvParse parse_csv(std::string_view text, CsvKind kind, std::size_t max_messages = 20);

}  // namespace commap::tools
