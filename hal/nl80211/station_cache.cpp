// StationCache: the nl80211 station table refreshed off the loop (hal/nl80211/station_cache.hpp).
#include "hal/nl80211/station_cache.hpp"

#include <algorithm>

namespace commap::hal::nl {

StationCache::StationCache(RssiSource& inner, const Clock& clock, std::span<const MacAddress> peers)
    : inner_(inner), clock_(clock) {
  peer_count_ = std::min(peers.size(), kMaxPeers);
  std::copy_n(peers.begin(), peer_count_, peers_.begin());
}

void StationCache::refresh() {
  const Nanos start = clock_.now();
  Table& t = tables_[back_];
  const std::optional<std::size_t> n = inner_.poll(scratch_);
  if (!n) {
    ++counters_.failed_refreshes;
  } else {
    t.count = std::min(*n, kMaxStations);
    std::copy_n(scratch_.begin(), t.count, t.readings.begin());
    // Several drivers leave stations out of a dump but answer for one MAC.
    for (std::size_t p = 0; p < peer_count_ && t.count < kMaxStations; ++p) {
      const bool listed = std::any_of(t.readings.begin(), t.readings.begin() + static_cast<std::ptrdiff_t>(t.count),
                                      [&](const RssiReading& r) { return r.mac == peers_[p]; });
      if (listed) continue;
      ++counters_.peer_queries;
      if (const std::optional<RssiReading> r = inner_.query(peers_[p])) t.readings[t.count++] = *r;
    }
    t.ever = true;
    t.drops = inner_.drops();
    // Publish: the written table becomes the middle one, marked fresh; the old middle is ours.
    back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & ~kFresh;
    ++counters_.refreshes;
  }
  counters_.last_refresh_took = clock_.now() - start;
  counters_.longest_refresh = std::max(counters_.longest_refresh, counters_.last_refresh_took);
}

void StationCache::take_latest() {
  if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return;
  front_ = middle_.exchange(front_, std::memory_order_acq_rel) & ~kFresh;
}

RssiReading StationCache::aged(const RssiReading& r, Nanos now) const {
  RssiReading a = r;
  // The signal is as old as the station said at the dump, plus the time since the dump.
  if (now > r.stamp) a.age = r.age + (now - r.stamp);
  return a;
}

std::optional<std::size_t> StationCache::poll(std::span<RssiReading> out) {
  take_latest();
  const Table& t = tables_[front_];
  if (!t.ever) return std::nullopt;
  const Nanos now = clock_.now();
  const std::size_t n = std::min(out.size(), t.count);
  for (std::size_t i = 0; i < n; ++i) out[i] = aged(t.readings[i], now);
  return n;
}

std::optional<RssiReading> StationCache::query(const MacAddress& mac) {
  take_latest();
  const Table& t = tables_[front_];
  for (std::size_t i = 0; i < t.count; ++i)
    if (t.readings[i].mac == mac) return aged(t.readings[i], clock_.now());
  return std::nullopt;
}

}  // namespace commap::hal::nl
