// Fuzzes the signal feed's decoder: any bytes are refused or decode to physical signals.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "hal/fake/signal_feed.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  commap::hal::fake::SignalFeed f;
  if (commap::hal::fake::decode_signal_feed({data, size}, f) == commap::hal::fake::FeedError::kNone) {
    if (f.count == 0 || f.count > commap::hal::fake::kMaxFeedPeers) std::abort();
    for (std::size_t i = 0; i < f.count; ++i)
      if (!std::isfinite(f.entries[i].signal_dbm) || f.entries[i].signal_dbm > 0 || f.entries[i].signal_dbm < -120) std::abort();
  }
  return 0;
}
