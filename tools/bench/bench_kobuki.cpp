// Kobuki decoder throughput: frame finder plus feedback decoding over an emulator stream, clean
// and with faults, in bytes per second on one core. The link carries 11.5 KB/s; the target is
// at least 10 MB/s.
#include <benchmark/benchmark.h>

#include <vector>

#include "hal/fake/kobuki_emulator.hpp"
#include "hal/kobuki/feedback.hpp"
#include "hal/kobuki/frame_finder.hpp"

namespace {

using namespace commap::hal;
using namespace commap::hal::kobuki;

// About 1 MB of feedback from a base that drives an arc (so the fields change from frame to frame).
std::vector<std::uint8_t> make_stream(const fake::KobukiFaults& faults) {
  fake::KobukiEmulatorConfig c;
  c.faults = faults;
  fake::KobukiEmulator emu(c);
  emu.receive(encode(BaseControl{250, 600}).span());
  std::vector<std::uint8_t> out;
  std::vector<std::uint8_t> buf(16384);
  while (out.size() < (1u << 20)) {
    emu.step(1000 * kNanosPerMilli);
    const std::size_t n = emu.take_output(buf);
    out.insert(out.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return out;
}

void run(benchmark::State& state, const std::vector<std::uint8_t>& stream) {
  const std::size_t chunk = static_cast<std::size_t>(state.range(0));
  FrameFinder finder;
  Feedback fb;
  std::uint64_t ok = 0;
  for (auto _ : state) {
    for (std::size_t pos = 0; pos < stream.size(); pos += chunk) {
      const std::size_t n = std::min(chunk, stream.size() - pos);
      finder.push(std::span<const std::uint8_t>(stream.data() + pos, n),
                  [&](std::span<const std::uint8_t> p) { ok += decode_payload(p, fb).ok; });
    }
    benchmark::DoNotOptimize(ok);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(stream.size()));
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(finder.counters().frames_ok), benchmark::Counter::kIsRate);
}

void BM_KobukiDecodeClean(benchmark::State& state) {
  static const std::vector<std::uint8_t> stream = make_stream({});
  run(state, stream);
}
BENCHMARK(BM_KobukiDecodeClean)->Arg(64)->Arg(256)->Arg(4096);

void BM_KobukiDecodeFaulty(benchmark::State& state) {
  fake::KobukiFaults f;
  f.bit_flip_per_byte = 0.01;
  f.garbage_per_frame = 0.05;
  f.false_header_per_frame = 0.05;
  static const std::vector<std::uint8_t> stream = make_stream(f);
  run(state, stream);
}
BENCHMARK(BM_KobukiDecodeFaulty)->Arg(256);

}  // namespace

BENCHMARK_MAIN();
