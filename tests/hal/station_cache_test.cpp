// StationCache, nl80211 off the loop: the loop's queries read the table the refresher published
// (never the source), with the signal's age advanced to now; a peer a dump leaves out is asked
// for alone; a failed dump keeps the old table, which goes stale; queries do not allocate; and
// a refresher and a reader running flat out never see a torn table.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "hal/fake/virtual_clock.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/nl80211/station_cache.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal::nl {
namespace {

constexpr MacAddress kA{2, 0, 0, 0, 0, 1}, kB{2, 0, 0, 0, 0, 2}, kC{2, 0, 0, 0, 0, 3};

// The card, scripted: a dump lists `dumped` with signal `level`; a query answers for `queried`.
// It counts its calls, which only the refresher may make.
class ScriptedCard final : public RssiSource {
 public:
  explicit ScriptedCard(const Clock& clock) : clock_(clock) {}
  std::optional<std::size_t> poll(std::span<RssiReading> out) override {
    polls.fetch_add(1);
    if (fail) return std::nullopt;
    std::size_t n = 0;
    for (const MacAddress& m : dumped) out[n++] = reading(m);
    return n;
  }
  std::optional<RssiReading> query(const MacAddress& mac) override {
    queries.fetch_add(1);
    for (const MacAddress& m : queried)
      if (m == mac) return reading(m);
    return std::nullopt;
  }
  RssiReading reading(const MacAddress& m) const {
    RssiReading r;
    r.mac = m;
    r.signal_dbm = level;
    r.signal_avg_dbm = level;  // the two agree in every table: a torn read would not
    r.age = 10 * kNanosPerMilli;
    r.stamp = clock_.now();
    return r;
  }
  std::vector<MacAddress> dumped, queried;
  double level = -50.0;
  bool fail = false;
  std::atomic<int> polls{0}, queries{0};

 private:
  const Clock& clock_;
};

TEST(StationCache, QueriesReadThePublishedTableNotTheCard) {
  VirtualClock clock(kNanosPerSecond);
  ScriptedCard card(clock);
  card.dumped = {kA};
  card.queried = {kB};  // left out of the dump, answered alone
  const MacAddress team[] = {kA, kB, kC};
  StationCache cache(card, clock, team);
  EXPECT_FALSE(cache.query(kA));  // nothing published yet
  EXPECT_FALSE(cache.poll(std::span<RssiReading>()).has_value());
  cache.refresh();
  EXPECT_EQ(card.polls.load(), 1);
  EXPECT_EQ(card.queries.load(), 2);  // kB and kC, not kA
  clock.advance(300 * kNanosPerMilli);
  std::uint64_t allocations = 0;
  for (int i = 0; i < 100; ++i) {
    test::HeapTripwire wire(test::HeapTripwire::Mode::kCount);
    const auto a = cache.query(kA);
    const auto b = cache.query(kB);
    const auto c = cache.query(kC);
    std::array<RssiReading, 8> all{};
    const auto n = cache.poll(all);
    allocations += wire.violations();
    ASSERT_TRUE(a && b && n);
    EXPECT_FALSE(c);
    EXPECT_EQ(*n, 2u);
    EXPECT_EQ(a->age, 310 * kNanosPerMilli);  // 10 ms at the dump, 300 ms since
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(card.polls.load(), 1);
  EXPECT_EQ(card.queries.load(), 2);
  EXPECT_EQ(cache.counters().refreshes, 1u);
  EXPECT_EQ(cache.counters().peer_queries, 2u);
}

TEST(StationCache, AFailedDumpKeepsTheOldTableWhichGoesStale) {
  VirtualClock clock(kNanosPerSecond);
  ScriptedCard card(clock);
  card.dumped = {kA};
  StationCache cache(card, clock, std::span<const MacAddress>());
  cache.refresh();
  card.fail = true;
  card.level = -70.0;
  clock.advance(2 * kNanosPerSecond);
  cache.refresh();
  EXPECT_EQ(cache.counters().failed_refreshes, 1u);
  const auto a = cache.query(kA);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->signal_dbm, -50.0);
  EXPECT_GT(a->age, kNanosPerSecond);  // the node refuses signals over 1 s old
  card.fail = false;
  cache.refresh();
  EXPECT_EQ(cache.query(kA)->signal_dbm, -70.0);
}

TEST(StationCache, ARefresherAndAReaderNeverSeeATornTable) {
  MonotonicClock clock;
  ScriptedCard card(clock);
  card.dumped = {kA, kB, kC};
  StationCache cache(card, clock, std::span<const MacAddress>());
  cache.refresh();
  std::atomic<bool> stop{false};
  std::thread refresher([&] {
    for (int i = 0; !stop.load(); ++i) {
      card.level = -30.0 - (i % 60);  // only the refresher's thread touches the card
      cache.refresh();
    }
  });
  int torn = 0, seen = 0;
  double last = 0.0;
  int changes = 0;
  // At least 300 ms, and on until the reader has seen the refresher's tables change (a loaded
  // machine may hold the refresher's thread back for a while), for at most 10 s.
  const Nanos start = clock.now();
  while (clock.now() < start + 300 * kNanosPerMilli || ((changes <= 10 || seen <= 1000) && clock.now() < start + 10 * kNanosPerSecond)) {
    std::array<RssiReading, 8> all{};
    const auto n = cache.poll(all);
    if (!n || *n != 3) { ++torn; continue; }
    for (std::size_t i = 0; i < *n; ++i) torn += all[i].signal_avg_dbm != all[i].signal_dbm || all[i].signal_dbm != all[0].signal_dbm;
    changes += all[0].signal_dbm != last;
    last = all[0].signal_dbm;
    ++seen;
  }
  stop.store(true);
  refresher.join();
  EXPECT_EQ(torn, 0);
  EXPECT_GT(seen, 1000);
  EXPECT_GT(changes, 10);  // the reader did see new tables as they came
}

}  // namespace
}  // namespace commap::hal::nl
