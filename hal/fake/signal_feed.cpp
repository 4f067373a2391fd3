// The signal feed's codec and its RSSI source (see signal_feed.hpp).
#include "hal/fake/signal_feed.hpp"

#include <netinet/in.h>

#include <cmath>
#include <cstring>

#include "common/capacities.hpp"
#include "common/crc32.hpp"
#include "common/le_bytes.hpp"

namespace commap::hal::fake {

namespace {
constexpr std::uint8_t kMagic[4] = {'C', 'M', 'S', 'G'};
constexpr std::uint8_t kVersion = 1;
constexpr int kMaxReadsPerPoll = capacity::kSignalDatagramsPerPoll;
bool physical(double dbm) { return std::isfinite(dbm) && dbm >= -120.0 && dbm <= 0.0; }
}  // namespace

const char* describe(FeedError e) {
  switch (e) {
    case FeedError::kNone: return "ok";
    case FeedError::kWrongSize: return "size does not match its count";
    case FeedError::kBadMagic: return "not a signal feed (magic)";
    case FeedError::kBadVersion: return "unknown version";
    case FeedError::kBadCount: return "count outside 1..16";
    case FeedError::kBadChecksum: return "CRC-32 mismatch";
    case FeedError::kImpossible: return "signal outside -120..0 dBm or not finite";
  }
  return "?";
}

std::size_t encode_signal_feed(const SignalFeed& feed, std::span<std::uint8_t, kMaxFeedBytes> out) {
  if (feed.count == 0 || feed.count > kMaxFeedPeers) return 0;
  for (std::size_t i = 0; i < feed.count; ++i)
    if (!physical(feed.entries[i].signal_dbm)) return 0;
  std::memcpy(out.data(), kMagic, 4);
  out[4] = kVersion;
  out[5] = static_cast<std::uint8_t>(feed.count);
  std::size_t at = 6;
  for (std::size_t i = 0; i < feed.count; ++i) {
    std::memcpy(out.data() + at, feed.entries[i].mac.data(), 6);
    le::put<float>(out.data() + at + 6, static_cast<float>(feed.entries[i].signal_dbm));
    at += 10;
  }
  le::put_u32(out.data() + at, crc32(std::span<const std::uint8_t>(out.data(), at)));
  return at + 4;
}

FeedError decode_signal_feed(std::span<const std::uint8_t> b, SignalFeed& out) {
  if (b.size() < 10) return FeedError::kWrongSize;
  if (std::memcmp(b.data(), kMagic, 4) != 0) return FeedError::kBadMagic;
  if (b[4] != kVersion) return FeedError::kBadVersion;
  const std::size_t n = b[5];
  if (n == 0 || n > kMaxFeedPeers) return FeedError::kBadCount;
  if (b.size() != 6 + 10 * n + 4) return FeedError::kWrongSize;
  const std::size_t body = 6 + 10 * n;
  if (le::get_u32(b.data() + body) != crc32(b.first(body))) return FeedError::kBadChecksum;
  SignalFeed f;
  f.count = n;
  for (std::size_t i = 0; i < n; ++i) {
    std::memcpy(f.entries[i].mac.data(), b.data() + 6 + 10 * i, 6);
    f.entries[i].signal_dbm = le::get<float>(b.data() + 6 + 10 * i + 6);
    if (!physical(f.entries[i].signal_dbm)) return FeedError::kImpossible;
  }
  out = f;
  return FeedError::kNone;
}

Result<std::unique_ptr<SignalFeedSource>> SignalFeedSource::open(std::uint16_t port, const Clock& clock, Nanos expiry) {
  auto socket = DatagramSocket::open("signal feed");
  if (!socket) return socket.error();
  in_addr loopback{};
  loopback.s_addr = htonl(INADDR_LOOPBACK);
  if (Status s = socket.value().bind(loopback, port); !s) return s.error();
  return std::unique_ptr<SignalFeedSource>(new SignalFeedSource(std::move(socket.value()), clock, expiry));
}

RssiSourceDrops SignalFeedSource::drops() const {
  RssiSourceDrops d;
  d.accepted = counters_.accepted;
  d.queue_full = counters_.queue_full;
  d.malformed = counters_.rejected;
  d.truncated = counters_.oversize;
  d.table_full = counters_.table_full;
  d.errors = counters_.socket_errors;
  return d;
}

void SignalFeedSource::drain() {
  // A world that sends faster than the robot reads loses signal the robot never sees: counted
  // as queue_full.
  (void)socket_.receive(buf_, kMaxReadsPerPoll, {counters_.queue_full, counters_.oversize, counters_.socket_errors},
                        [this](std::span<const std::uint8_t> datagram) {
                          SignalFeed f;
                          if (decode_signal_feed(datagram, f) != FeedError::kNone) {
                            ++counters_.rejected;
                          } else {
                            ++counters_.accepted;
                            take(f);
                          }
                          return false;  // every waiting datagram
                        });
}

void SignalFeedSource::take(const SignalFeed& f) {
  const Nanos now = clock_.now();
  for (std::size_t e = 0; e < f.count; ++e) {
    Peer* slot = nullptr;
    for (Peer& p : peers_) {
      if (p.used && p.mac == f.entries[e].mac) { slot = &p; break; }
      if (slot == nullptr && !p.used) slot = &p;
    }
    if (slot == nullptr) {  // more peers than the table: a datagram names at most 16, a world more
      ++counters_.table_full;
      continue;
    }
    *slot = {true, f.entries[e].mac, f.entries[e].signal_dbm, now};
  }
}

std::optional<std::size_t> SignalFeedSource::poll(std::span<RssiReading> out) {
  drain();
  const Nanos now = clock_.now();
  std::size_t n = 0;
  for (const Peer& p : peers_) {
    if (n >= out.size()) break;
    if (!p.used || now - p.at > expiry_) continue;
    RssiReading r;
    r.mac = p.mac;
    r.signal_dbm = p.signal_dbm;
    r.age = now - p.at;
    r.stamp = now;
    out[n++] = r;
  }
  return n;
}

std::optional<RssiReading> SignalFeedSource::query(const MacAddress& mac) {
  drain();
  const Nanos now = clock_.now();
  for (const Peer& p : peers_) {
    if (!p.used || p.mac != mac || now - p.at > expiry_) continue;
    RssiReading r;
    r.mac = p.mac;
    r.signal_dbm = p.signal_dbm;
    r.age = now - p.at;
    r.stamp = now;
    return r;
  }
  return std::nullopt;
}

}  // namespace commap::hal::fake
