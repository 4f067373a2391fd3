// libFuzzer target for the readings / pairs CSV parser (both kinds). Checks its invariants:
// every accepted row is finite and carries a line number within the input, and no more rows and
// bad rows are reported than the input has lines.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tools/lib/readings_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::size_t lines = 1;
  for (char c : text) lines += c == '\n' ? 1 : 0;
  for (auto kind : {commap::tools::CsvKind::kReadings, commap::tools::CsvKind::kPairs}) {
    const auto p = commap::tools::parse_csv(text, kind, 5);
    if (p.rows.size() + p.bad_rows > lines || p.bad_rows > p.error_count) std::abort();
    if (p.errors.size() > 5 || p.errors.size() > p.error_count) std::abort();
    for (const auto& r : p.rows) {
      if (r.line == 0 || r.line > lines) std::abort();
      if (!std::isfinite(r.pair.src.x) || !std::isfinite(r.pair.src.y) || !std::isfinite(r.pair.dst.x) ||
          !std::isfinite(r.pair.dst.y) || !std::isfinite(r.rssi_dbm))
        std::abort();
    }
  }
  return 0;
}
