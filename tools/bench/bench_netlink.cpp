// nl80211 parsing cost: one station dump of 8 or 32 peers (kernel layout, two recv() chunks)
// through the parser, and a whole StationReader poll over canned replies. Not a target of the
// issue (a poll runs a few times a second); it shows the parse is bounded and cheap.
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "hal/fake/canned_netlink.hpp"
#include "hal/fake/virtual_clock.hpp"
#include "hal/nl80211/station_parser.hpp"
#include "hal/nl80211/station_reader.hpp"

namespace {

using namespace commap::hal;
constexpr std::uint16_t kFamily = 0x1d;

std::vector<std::vector<std::uint8_t>> dump(int stations, std::uint32_t seq) {
  std::vector<std::vector<std::uint8_t>> chunks;
  std::vector<std::uint8_t> buf(16384);
  const auto ref = fake::reference_stations();
  for (int part = 0; part < 2; ++part) {
    nl::NetlinkWriter w(buf);
    for (int i = part * stations / 2; i < (part + 1) * stations / 2; ++i) {
      fake::CannedStation s = ref[static_cast<std::size_t>(i) % ref.size()];
      s.mac[5] = static_cast<std::uint8_t>(i);
      fake::write_station(w, kFamily, seq, s);
    }
    if (part == 1) fake::write_done(w, seq);
    chunks.emplace_back(w.bytes().begin(), w.bytes().end());
  }
  return chunks;
}

void BM_ParseDump(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto chunks = dump(n, 1);
  std::array<nl::StationInfo, kMaxPeers> out{};
  std::size_t bytes = 0;
  for (const auto& c : chunks) bytes += c.size();
  for (auto _ : state) {
    nl::StationDumpParser p;
    p.begin(kFamily, 1);
    std::size_t k = 0;
    for (const auto& c : chunks) benchmark::DoNotOptimize(p.feed(c, out, k));
    benchmark::DoNotOptimize(k);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_ParseDump)->Arg(8)->Arg(32);

void BM_ReaderPoll(benchmark::State& state) {
  const auto chunks = dump(32, 0);
  fake::CannedTransport t;
  // Enough canned replies for the benchmark's iterations, queued in batches outside the timing.
  VirtualClock clock;
  PeerTable peers;
  nl::StationReader reader(t, clock, peers, nl::StationReaderConfig{3, kFamily, kNanosPerSecond});
  std::array<RssiReading, kMaxPeers> out{};
  for (auto _ : state) {
    if (t.pending() == 0) {
      state.PauseTiming();
      for (int i = 0; i < 1000; ++i)
        for (const auto& c : chunks) t.queue(c);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(reader.poll(out));
  }
  state.SetItemsProcessed(state.iterations() * 32);
}
BENCHMARK(BM_ReaderPoll);

}  // namespace

BENCHMARK_MAIN();
