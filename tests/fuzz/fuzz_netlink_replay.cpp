// libFuzzer target: commap-rssi's capture replay (hal/nl80211/replay.hpp): capture framing,
// family reply and station dumps together, as `commap-rssi --replay FILE` runs them. Any input
// must replay or stop with "offset N: ..." inside the file, never crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>

#include "hal/nl80211/replay.hpp"
#include "tools/lib/station_json.hpp"

using namespace commap::hal::nl;
using commap::tools::format_station_json;

namespace {
class CheckingSink final : public StationSink {
 public:
  void on_station(const StationInfo& s) override {
    char line[256];
    if (format_station_json(s, nullptr, line) == 0) std::abort();  // always fits
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CheckingSink sink;
  const ReplayResult r = replay_capture(std::span<const std::uint8_t>(data, size), sink);
  if (!r.ok) {
    if (r.error.rfind("offset ", 0) != 0) std::abort();
    const unsigned long long at = std::stoull(r.error.substr(7));
    if (at > size) std::abort();
  }
  return 0;
}
