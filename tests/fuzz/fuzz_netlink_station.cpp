// libFuzzer target: the nl80211 reply parsers (hal/nl80211/station_parser.hpp). The input is a
// sequence of recv() chunks, each a u16 little-endian length then that many bytes (a short last
// chunk takes what is left); the first byte picks the parser mode. Every chunk also goes through
// the family-reply parser. Any input must parse or be rejected with a reason, never read out of
// bounds, and never produce more stations than the output holds.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "hal/nl80211/station_parser.hpp"

using namespace commap::hal::nl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  std::span<const std::uint8_t> rest(data + 1, size - 1);
  StationDumpParser parser;
  // Known family or "take as found"; sequence checked or not.
  parser.begin((mode & 1) ? std::optional<std::uint16_t>(0x1d) : std::nullopt,
               (mode & 2) ? std::optional<std::uint32_t>(2) : std::nullopt);
  std::array<StationInfo, 4> out{};
  std::size_t n = 0;
  while (!rest.empty()) {
    std::size_t len = rest.size();
    if (rest.size() >= 2) {
      len = static_cast<std::size_t>(rest[0]) | static_cast<std::size_t>(rest[1]) << 8;
      rest = rest.subspan(2);
      if (len > rest.size()) len = rest.size();
    }
    const std::span<const std::uint8_t> chunk = rest.first(len);
    rest = rest.subspan(len);
    const FamilyReply fr = parse_family_reply(chunk, (mode & 4) ? std::optional<std::uint32_t>(1) : std::nullopt);
    if (fr.status == FamilyReply::Status::kMalformed && fr.report.offset > chunk.size()) std::abort();
    const FeedResult f = parser.feed(chunk, out, n);
    if (n > out.size()) std::abort();
    if (f.state == DumpState::kMalformed &&
        (f.report.problem == Problem::kNone || f.report.offset > chunk.size()))
      std::abort();
    if (f.state == DumpState::kKernelError && f.error == 0) std::abort();
    for (std::size_t i = 0; i < n; ++i) {
      if (out[i].signal_dbm && *out[i].signal_dbm > -1) std::abort();
      if (out[i].signal_avg_dbm && *out[i].signal_avg_dbm > -1) std::abort();
    }
    if (f.state != DumpState::kMore) {
      n = 0;
      parser.begin(parser.family(), std::nullopt);
    }
  }
  const NetlinkCounters& c = parser.counters();
  if (c.stations > c.messages) std::abort();
  return 0;
}
