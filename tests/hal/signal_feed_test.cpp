// The signal feed: codec round trip and every rejection; the RSSI source over loopback UDP.
#include "hal/fake/signal_feed.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>

#include "hal/fake/virtual_clock.hpp"

namespace commap::hal::fake {
namespace {

SignalFeed two_peers() {
  SignalFeed f;
  f.count = 2;
  f.entries[0] = {{2, 0, 0, 0, 0, 1}, -61.5};
  f.entries[1] = {{2, 0, 0, 0, 0, 2}, -88.25};
  return f;
}

TEST(SignalFeed, RoundTrip) {
  std::array<std::uint8_t, kMaxFeedBytes> buf{};
  const std::size_t n = encode_signal_feed(two_peers(), buf);
  ASSERT_EQ(n, 6u + 20u + 4u);
  SignalFeed back;
  ASSERT_EQ(decode_signal_feed(std::span<const std::uint8_t>(buf.data(), n), back), FeedError::kNone);
  ASSERT_EQ(back.count, 2u);
  EXPECT_EQ(back.entries[1].mac, (MacAddress{2, 0, 0, 0, 0, 2}));
  EXPECT_EQ(back.entries[1].signal_dbm, -88.25);
}

TEST(SignalFeed, RejectsWhatIsNotAFeed) {
  std::array<std::uint8_t, kMaxFeedBytes> buf{};
  const std::size_t n = encode_signal_feed(two_peers(), buf);
  SignalFeed out;
  auto dec = [&](std::span<const std::uint8_t> b) { return decode_signal_feed(b, out); };
  EXPECT_EQ(dec(std::span<const std::uint8_t>(buf.data(), 5)), FeedError::kWrongSize);
  EXPECT_EQ(dec(std::span<const std::uint8_t>(buf.data(), n - 1)), FeedError::kWrongSize);
  auto flipped = buf;
  flipped[0] ^= 1;
  EXPECT_EQ(dec(std::span<const std::uint8_t>(flipped.data(), n)), FeedError::kBadMagic);
  flipped = buf;
  flipped[4] = 2;
  EXPECT_EQ(dec(std::span<const std::uint8_t>(flipped.data(), n)), FeedError::kBadVersion);
  flipped = buf;
  flipped[5] = 0;
  EXPECT_EQ(dec(std::span<const std::uint8_t>(flipped.data(), n)), FeedError::kBadCount);
  flipped = buf;
  flipped[9] ^= 0x40;
  EXPECT_EQ(dec(std::span<const std::uint8_t>(flipped.data(), n)), FeedError::kBadChecksum);
  SignalFeed bad = two_peers();
  bad.entries[0].signal_dbm = std::nan("");
  EXPECT_EQ(encode_signal_feed(bad, buf), 0u);
  bad.entries[0].signal_dbm = 5.0;
  EXPECT_EQ(encode_signal_feed(bad, buf), 0u);
  bad.count = 0;
  EXPECT_EQ(encode_signal_feed(bad, buf), 0u);
}

TEST(SignalFeedSource, ServesWhatTheWorldSentUntilItExpires) {
  VirtualClock clock(kNanosPerSecond);
  auto src = SignalFeedSource::open(0, clock);
  ASSERT_TRUE(src.ok()) << src.error().message;
  auto& s = *src.value();
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(s.bound_port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::array<std::uint8_t, kMaxFeedBytes> buf{};
  const std::size_t n = encode_signal_feed(two_peers(), buf);
  ASSERT_EQ(::sendto(fd, buf.data(), n, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to), static_cast<ssize_t>(n));
  const std::uint8_t junk[7] = {1, 2, 3, 4, 5, 6, 7};
  ASSERT_EQ(::sendto(fd, junk, sizeof junk, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to), 7);
  ::usleep(20000);
  auto r = s.query({2, 0, 0, 0, 0, 2});
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->signal_dbm, -88.25);
  EXPECT_EQ(s.counters().accepted, 1u);
  EXPECT_EQ(s.counters().rejected, 1u);
  std::array<RssiReading, 4> all{};
  EXPECT_EQ(s.poll(all).value_or(0), 2u);
  EXPECT_FALSE(s.query({2, 0, 0, 0, 0, 9}).has_value());
  (void)clock.advance(3 * kNanosPerSecond);
  EXPECT_FALSE(s.query({2, 0, 0, 0, 0, 2}).has_value());
  ::close(fd);
}

// Every datagram the feed drops is counted, by layer: a flood the kernel's receive queue cannot
// hold (SO_RXQ_OVFL), junk, and entries for more peers than the table holds.
TEST(SignalFeedSource, CountsWhatItDropsAtEveryLayer) {
  VirtualClock clock(kNanosPerSecond);
  auto src = SignalFeedSource::open(0, clock);
  ASSERT_TRUE(src.ok()) << src.error().message;
  auto& s = *src.value();
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(s.bound_port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  auto send = [&](std::span<const std::uint8_t> b) {
    return ::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) ==
           static_cast<ssize_t>(b.size());
  };
  std::array<std::uint8_t, kMaxFeedBytes> buf{};
  const std::size_t n = encode_signal_feed(two_peers(), buf);
  // More than the default receive buffer holds, unread.
  constexpr int kFlood = 4000;
  for (int i = 0; i < kFlood; ++i) ASSERT_TRUE(send({buf.data(), n}));
  std::array<RssiReading, 4> all{};
  for (std::uint64_t before = ~0ULL; before != s.counters().accepted;) {
    before = s.counters().accepted;
    (void)s.poll(all);
  }
  // One more after the queue drained: it carries the kernel's whole count.
  ASSERT_TRUE(send({buf.data(), n}));
  ::usleep(20000);
  (void)s.poll(all);
  const RssiSourceDrops d = s.drops();
  EXPECT_GT(d.queue_full, 0u);
  EXPECT_EQ(d.accepted + d.queue_full, static_cast<std::uint64_t>(kFlood + 1));
  // Junk, and a 17th and an 18th peer: the table holds 16.
  const std::uint8_t junk[7] = {1, 2, 3, 4, 5, 6, 7};
  ASSERT_TRUE(send(junk));
  for (int round = 0; round < 2; ++round) {
    SignalFeed f;
    f.count = kMaxFeedPeers;
    for (std::size_t i = 0; i < f.count; ++i)
      f.entries[i] = {{2, 0, 0, 0, static_cast<std::uint8_t>(round), static_cast<std::uint8_t>(i)}, -70.0};
    const std::size_t m = encode_signal_feed(f, buf);
    ASSERT_GT(m, 0u);
    ASSERT_TRUE(send({buf.data(), m}));
  }
  ::usleep(20000);
  (void)s.poll(all);
  EXPECT_EQ(s.drops().malformed, 1u);
  // The flood named 2 peers; round 0 names them and 14 more (the table is full), round 1 16 new.
  EXPECT_EQ(s.drops().table_full, 16u);
  EXPECT_EQ(s.drops().errors, 0u);
  ::close(fd);
}

}  // namespace
}  // namespace commap::hal::fake
