// The station table off the loop: a thread of its own asks nl80211 (a dump, then one query per
// team peer the dump left out: each may wait up to the reader's budget, 200 ms), and the loop
// reads the latest table it published, at once. Publication is a triple buffer (one writer, one
// reader, one atomic index): neither side waits for the other and nothing allocates.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "common/capacities.hpp"
#include "hal/clock.hpp"
#include "hal/rssi_source.hpp"

namespace commap::hal::nl {

struct StationCacheCounters {
  std::uint64_t refreshes = 0;        // tables published
  std::uint64_t failed_refreshes = 0; // the dump failed: the last table stays, ageing
  std::uint64_t peer_queries = 0;     // single-station queries for peers a dump left out
  Nanos last_refresh_took = 0;        // the refresher's last round, clock time (blocking, off the loop)
  Nanos longest_refresh = 0;
};

class StationCache final : public RssiSource {
 public:
  static constexpr std::size_t kMaxStations = capacity::kMaxStations;
  static constexpr std::size_t kMaxPeers = capacity::kAskedPeers;

  // `inner` is only ever called from refresh(); `peers` are the team's MACs (copied, at most
  // kMaxPeers) to ask for one by one when a dump does not list them.
  StationCache(RssiSource& inner, const Clock& clock, std::span<const MacAddress> peers);
  StationCache(const StationCache&) = delete;
  StationCache& operator=(const StationCache&) = delete;

  // The refresher thread: one round of asking, then the table is published.
  void refresh();

  // The loop thread: the latest published table, each reading's age advanced to now (so a table
  // that stopped coming goes stale and the node refuses it). Never waits, never allocates.
  std::optional<std::size_t> poll(std::span<RssiReading> out) override;
  std::optional<RssiReading> query(const MacAddress& mac) override;
  // The reader's drops as of the table the loop last took (they travel with the table).
  RssiSourceDrops drops() const override { return tables_[front_].drops; }

  // The refresher's counters (written by its thread; read them when it is stopped, or as a hint).
  const StationCacheCounters& counters() const { return counters_; }

 private:
  struct Table {
    std::array<RssiReading, kMaxStations> readings{};
    std::size_t count = 0;
    bool ever = false;  // a refresh has filled it at least once
    RssiSourceDrops drops{};  // the reader's, when this table was filled
  };
  void take_latest();
  RssiReading aged(const RssiReading& r, Nanos now) const;

  RssiSource& inner_;
  const Clock& clock_;
  std::array<MacAddress, kMaxPeers> peers_{};
  std::size_t peer_count_ = 0;
  std::array<Table, 3> tables_{};
  static constexpr unsigned kFresh = 4;  // the middle table holds a table the reader has not taken
  std::atomic<unsigned> middle_{1};
  unsigned back_ = 0;   // the writer's
  unsigned front_ = 2;  // the reader's
  std::array<RssiReading, kMaxStations> scratch_{};
  StationCacheCounters counters_;
};

}  // namespace commap::hal::nl
