// The pose sources: the external localiser's datagrams (pure and over real loopback UDP) and
// dead reckoning over odometry samples.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <numbers>

#include "hal/fake/virtual_clock.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/pose/external_pose_source.hpp"
#include "hal/pose/udp_pose_source.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal {
namespace {

std::array<std::uint8_t, kPoseDatagramBytes> datagram(int robot, Nanos stamp, double x) {
  PoseDatagram p;
  p.robot_id = robot;
  p.stamp_ns = stamp;
  p.x = x;
  p.y = 2.0;
  p.yaw = 0.5;
  p.covariance = {0.01, 0, 0, 0.01, 0, 0.002};
  std::array<std::uint8_t, kPoseDatagramBytes> b{};
  EXPECT_EQ(encode_pose_datagram(p, b), PoseDatagramError::kNone);
  return b;
}

TEST(PoseExternal, ServesTheNewestPoseForThisRobotWhileFresh) {
  ExternalPoseSource src(ExternalPoseConfig{3, 500 * kNanosPerMilli, true});
  EXPECT_FALSE(src.pose(0).has_value());
  EXPECT_EQ(src.on_datagram(datagram(3, 1000, 1.0), 1100), PoseDatagramError::kNone);
  auto p = src.pose(2000);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->x, 1.0);
  EXPECT_EQ(p->stamp, 1000);
  EXPECT_EQ(p->covariance[5], 0.002);
  src.on_datagram(datagram(4, 3000, 9.0), 3000);  // another robot's
  src.on_datagram(datagram(3, 900, 7.0), 3000);   // older than what we hold
  src.on_datagram(datagram(3, 5000, 2.0), 5000);
  p = src.pose(5000);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->x, 2.0);
  EXPECT_FALSE(src.pose(5000 + 500 * kNanosPerMilli + 1).has_value());  // stale
  auto bad = datagram(3, 6000, 3.0);
  bad[40] ^= 0x10;
  EXPECT_EQ(src.on_datagram(bad, 6000), PoseDatagramError::kBadChecksum);
  EXPECT_EQ(src.on_datagram(std::span<const std::uint8_t>(bad).first(10), 6000),
            PoseDatagramError::kWrongSize);
  const auto& c = src.counters();
  EXPECT_EQ(c.accepted, 2u);
  EXPECT_EQ(c.other_robot, 1u);
  EXPECT_EQ(c.out_of_order, 1u);
  EXPECT_EQ(c.bad_checksum, 1u);
  EXPECT_EQ(c.malformed, 1u);
}

TEST(PoseExternal, ReceiveTimeIsUsedWhenTheLocaliserClockIsNotOurs) {
  ExternalPoseSource src(ExternalPoseConfig{1, kNanosPerSecond, false});
  src.on_datagram(datagram(1, 123456789, 1.0), 5000);
  const auto p = src.pose(5000);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->stamp, 5000);
}

TEST(PoseExternal, OverRealLoopbackUdp) {
  MonotonicClock clock;
  UdpPoseConfig c;
  c.pose = ExternalPoseConfig{2, kNanosPerSecond, true};
  c.port = 0;
  auto opened = UdpPoseSource::open(c, clock);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  auto src = std::move(opened).value();
  ASSERT_NE(src, nullptr);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(src->bound_port());
  ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  const Nanos now = clock.now();
  const auto d = datagram(2, now, 4.5);
  std::array<std::uint8_t, 200> big{};
  ASSERT_EQ(::sendto(fd, big.data(), big.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to), 200);
  ASSERT_EQ(::sendto(fd, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
            static_cast<ssize_t>(d.size()));
  std::optional<PoseEstimate> p;
  for (int i = 0; i < 2000 && !p; ++i) {
    p = src->pose(clock.now());
    if (!p) ::usleep(500);
  }
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->x, 4.5);
  EXPECT_EQ(src->oversize(), 1u);
  ::close(fd);
  // Polling an empty socket does not allocate.
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  (void)src->pose(clock.now());
  EXPECT_EQ(wire.violations(), 0u);
}

// Every pose datagram dropped is counted by layer: a flood the kernel's queue cannot hold
// (SO_RXQ_OVFL), oversize, malformed, for another robot.
TEST(PoseExternal, CountsWhatItDropsAtEveryLayer) {
  MonotonicClock clock;
  UdpPoseConfig c;
  c.pose = ExternalPoseConfig{2, kNanosPerSecond, true};
  c.port = 0;
  auto opened = UdpPoseSource::open(c, clock);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  auto src = std::move(opened).value();
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(src->bound_port());
  ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  auto send = [&](const std::uint8_t* b, std::size_t n) {
    return ::sendto(fd, b, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to) == static_cast<ssize_t>(n);
  };
  constexpr int kFlood = 4000;
  for (int i = 0; i < kFlood; ++i) {
    const auto d = datagram(2, clock.now() + i, 1.0);
    ASSERT_TRUE(send(d.data(), d.size()));
  }
  for (std::uint64_t before = ~0ULL; before != src->drops().accepted;) {
    before = src->drops().accepted;
    (void)src->pose(clock.now());
  }
  auto other = datagram(3, clock.now(), 1.0);
  auto bad = datagram(2, clock.now(), 1.0);
  bad[20] ^= 0x40;  // the CRC no longer matches
  std::array<std::uint8_t, 200> big{};
  ASSERT_TRUE(send(other.data(), other.size()));
  ASSERT_TRUE(send(bad.data(), bad.size()));
  ASSERT_TRUE(send(big.data(), big.size()));
  ::usleep(20000);
  (void)src->pose(clock.now());
  const PoseSourceDrops d = src->drops();
  EXPECT_GT(d.queue_full, 0u);
  EXPECT_EQ(d.accepted + d.queue_full + d.out_of_order, static_cast<std::uint64_t>(kFlood)) << d.out_of_order;
  EXPECT_EQ(d.other_robot, 1u);
  EXPECT_EQ(d.malformed, 1u);
  EXPECT_EQ(d.oversize, 1u);
  EXPECT_EQ(d.errors, 0u);
  ::close(fd);
}

}  // namespace
}  // namespace commap::hal
