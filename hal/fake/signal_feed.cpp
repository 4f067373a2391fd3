// The signal feed's codec and its RSSI source (see signal_feed.hpp).
#include "hal/fake/signal_feed.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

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
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{std::string("signal feed: socket: ") + std::strerror(errno)};
  std::unique_ptr<SignalFeedSource> s(new SignalFeedSource(fd, clock, expiry));
  // Each datagram then comes with the kernel's count of those it dropped for a full queue.
  const int one = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0)
    return Error{std::string("signal feed: SO_RXQ_OVFL: ") + std::strerror(errno)};
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = htons(port);
  local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0)
    return Error{"signal feed: bind 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno)};
  socklen_t len = sizeof local;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) == 0) s->port_ = ntohs(local.sin_port);
  return s;
}

SignalFeedSource::~SignalFeedSource() {
  if (fd_ >= 0) ::close(fd_);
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
  for (int i = 0; i < kMaxReadsPerPoll; ++i) {
    iovec iov{buf_.data(), buf_.size()};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control_.data();
    msg.msg_controllen = control_.size();
    const ssize_t k = ::recvmsg(fd_, &msg, MSG_DONTWAIT | MSG_TRUNC);
    if (k < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) ++counters_.socket_errors;
      return;
    }
    // The kernel's count of datagrams it dropped for a full receive queue (cumulative, 32 bits):
    // a world that sends faster than the robot reads loses signal the robot never sees.
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        counters_.queue_full = dropped;
      }
    }
    if (static_cast<std::size_t>(k) > kMaxFeedBytes) {
      ++counters_.oversize;
      continue;
    }
    SignalFeed f;
    if (decode_signal_feed({buf_.data(), static_cast<std::size_t>(k)}, f) != FeedError::kNone) {
      ++counters_.rejected;
      continue;
    }
    ++counters_.accepted;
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
