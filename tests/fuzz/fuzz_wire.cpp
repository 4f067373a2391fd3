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
  Message m;
  const Rejection r = decode(d, key(), window, counters, m);
  if (r == Rejection::kNone) {
    std::array<std::uint8_t, kMaxDatagram> again{};
    const std::size_t n = encode(m, key(), again);
    // Decoding wraps the yaw into (-pi, pi], so the bytes may differ there; the message may not.
    if (n == 0) std::abort();
    ReplayWindow w2;
    Message m2;
    if (decode(std::span(again).first(n), key(), w2, counters, m2) != Rejection::kNone) std::abort();
    std::array<std::uint8_t, kMaxDatagram> third{};
    const std::size_t n3 = encode(m2, key(), third);
    if (n3 != n || std::memcmp(third.data(), again.data(), n) != 0) std::abort();
    // The same datagram again is a replay.
    if (decode(d, key(), window, counters, m2) != Rejection::kReplayed) std::abort();
  } else if (counters.rejected_total() != 1) {
    std::abort();
  }
  return 0;
}
