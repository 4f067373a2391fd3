// libFuzzer target for the wire protocol decoder (firmware/wire/). The first byte picks the mode:
// even: the rest is a datagram as received (mostly refused before the tag verifies); odd: the
// rest is header and body, signed here with the test key, so the body parser sees every input.
// Whatever is accepted must re-encode to the same bytes and decode again; nothing may crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "firmware/wire/messages.hpp"

using namespace commap::firmware::wire;

namespace {
const TeamKey& key() {
  static const TeamKey k = [] {
    std::array<std::uint8_t, kKeyBytes> b{};
    for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(i * 7 + 1);
    return TeamKey(std::span<const std::uint8_t, kKeyBytes>(b));
  }();
  return k;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool sign = data[0] & 1;
  std::vector<std::uint8_t> d(data + 1, data + size);
  if (sign) {
    if (d.size() > kMaxDatagram - kTagBytes) d.resize(kMaxDatagram - kTagBytes);
    const Tag t = key().sign(d);
    d.insert(d.end(), t.begin(), t.end());
  }
  ReplayWindow window;
  WireCounters counters;
  const Decoded got = decode(d, key(), window, counters);
  if (got.ok()) {
    std::array<std::uint8_t, kMaxDatagram> again{};
    const Encoded n = encode(got.value(), key(), again);
    // Decoding wraps the yaw into (-pi, pi], so the bytes may differ there; the message may not.
    if (!n.ok()) std::abort();
    ReplayWindow w2;
    const Decoded m2 = decode(std::span(again).first(n.value()), key(), w2, counters);
    if (!m2.ok()) std::abort();
    std::array<std::uint8_t, kMaxDatagram> third{};
    const Encoded n3 = encode(m2.value(), key(), third);
    if (!n3.ok() || n3.value() != n.value() || std::memcmp(third.data(), again.data(), n.value()) != 0) std::abort();
    // The same datagram again is a replay.
    const Decoded replay = decode(d, key(), window, counters);
    if (replay.ok() || replay.error() != DecodeError::kReplayed) std::abort();
  } else if (counters.rejected_total() != 1 || counters.rejected[static_cast<std::size_t>(got.error())] != 1) {
    std::abort();
  }
  return 0;
}
