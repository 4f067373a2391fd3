// Tests of hal/linux/datagram_socket: the shared UDP receive side of the radio, the pose source
// and the signal feed. Reads are bounded per call, datagrams longer than the buffer are counted
// and dropped, the kernel's drops for a full queue are counted, a bind failure names the
// address, and receiving never allocates.
#include "hal/linux/datagram_socket.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tests/support/heap_tripwire.hpp"

namespace commap::hal {
namespace {

in_addr loopback() {
  in_addr a{};
  a.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

struct Counts {
  std::uint64_t queue_full = 0, oversize = 0, errors = 0;
  DatagramCounts refs() { return {queue_full, oversize, errors}; }
};

// A bound socket on 127.0.0.1 and a plain socket that sends to it.
struct Rig {
  DatagramSocket socket;
  int sender = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};

  explicit Rig(DatagramSocket s) : socket(std::move(s)) {
    to.sin_family = AF_INET;
    to.sin_addr = loopback();
    to.sin_port = htons(socket.bound_port());
  }
  ~Rig() { ::close(sender); }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;
  bool send(std::size_t size, std::uint8_t fill) {
    const std::vector<std::uint8_t> b(size, fill);
    return ::sendto(sender, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) ==
           static_cast<ssize_t>(size);
  }
};

Rig bound_rig() {
  auto s = DatagramSocket::open("test");
  EXPECT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(s.value().bind(loopback(), 0).ok());
  EXPECT_NE(s.value().bound_port(), 0);
  return Rig(std::move(s.value()));
}

TEST(DatagramSocket, ReadsWhatFitsAndCountsWhatDoesNot) {
  Rig rig = bound_rig();
  Counts c;
  std::array<std::uint8_t, 8> buf{};
  std::vector<std::size_t> sizes;
  auto take_all = [&](std::span<const std::uint8_t> d) {
    sizes.push_back(d.size());
    return false;
  };
  EXPECT_FALSE(rig.socket.receive(buf, 10, c.refs(), take_all));  // nothing waiting
  EXPECT_TRUE(sizes.empty());
  ASSERT_TRUE(rig.send(4, 1));
  ASSERT_TRUE(rig.send(9, 2));  // one byte more than the buffer
  ASSERT_TRUE(rig.send(8, 3));  // exactly the buffer
  EXPECT_FALSE(rig.socket.receive(buf, 10, c.refs(), take_all));
  EXPECT_EQ(sizes, (std::vector<std::size_t>{4, 8}));
  EXPECT_EQ(buf[0], 3);
  EXPECT_EQ(c.oversize, 1u);
  EXPECT_EQ(c.errors, 0u);
  EXPECT_EQ(c.queue_full, 0u);
}

TEST(DatagramSocket, AtMostMaxReadsPerCallAndTheCallerMayStopEarly) {
  Rig rig = bound_rig();
  Counts c;
  std::array<std::uint8_t, 16> buf{};
  for (std::uint8_t i = 0; i < 5; ++i) ASSERT_TRUE(rig.send(2, i));
  int seen = 0;
  auto count = [&](std::span<const std::uint8_t>) { return ++seen, false; };
  EXPECT_FALSE(rig.socket.receive(buf, 2, c.refs(), count));
  EXPECT_EQ(seen, 2);
  // Stopping at the first: the others stay queued, in order.
  std::uint8_t first = 0xff;
  EXPECT_TRUE(rig.socket.receive(buf, 10, c.refs(), [&](std::span<const std::uint8_t> d) {
    first = d[0];
    return true;
  }));
  EXPECT_EQ(first, 2);
  seen = 0;
  EXPECT_FALSE(rig.socket.receive(buf, 10, c.refs(), count));
  EXPECT_EQ(seen, 2);
}

TEST(DatagramSocket, CountsTheKernelsDropsForAFullQueue) {
  Rig rig = bound_rig();
  const int small = 4096;  // the kernel doubles it; a few dozen datagrams of 200 bytes fill it
  ASSERT_EQ(::setsockopt(rig.socket.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small), 0);
  constexpr int kFlood = 500;
  for (int i = 0; i < kFlood; ++i) ASSERT_TRUE(rig.send(200, 7));
  Counts c;
  std::array<std::uint8_t, 256> buf{};
  std::uint64_t received = 0;
  auto count = [&](std::span<const std::uint8_t>) { return ++received, false; };
  for (std::uint64_t before = ~0ULL; before != received;) {
    before = received;
    (void)rig.socket.receive(buf, 1000, c.refs(), count);
  }
  // One more after the queue drained: it carries the kernel's whole count.
  ASSERT_TRUE(rig.send(200, 8));
  ::usleep(20000);
  (void)rig.socket.receive(buf, 1000, c.refs(), count);
  EXPECT_GT(c.queue_full, 0u);
  EXPECT_EQ(received + c.queue_full, static_cast<std::uint64_t>(kFlood + 1));
}

TEST(DatagramSocket, ReceivingNeverAllocates) {
  Rig rig = bound_rig();
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(rig.send(4, 1));
  ASSERT_TRUE(rig.send(64, 1));  // oversize for the buffer
  Counts c;
  std::array<std::uint8_t, 8> buf{};
  int seen = 0;
  {
    test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
    (void)rig.socket.receive(buf, 10, c.refs(), [&](std::span<const std::uint8_t>) { return ++seen, false; });
    (void)rig.socket.receive(buf, 10, c.refs(), [&](std::span<const std::uint8_t>) { return ++seen, false; });
    EXPECT_EQ(wire.violations(), 0u);
  }
  EXPECT_EQ(seen, 3);
  EXPECT_EQ(c.oversize, 1u);
}

TEST(DatagramSocket, ABindThatFailsNamesWhoTheAddressAndWhy) {
  Rig rig = bound_rig();
  auto other = DatagramSocket::open("pose");
  ASSERT_TRUE(other.ok());
  const std::uint16_t port = rig.socket.bound_port();
  const Status s = other.value().bind(loopback(), port);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "pose: bind 127.0.0.1:" + std::to_string(port) + ": Address already in use");
  // A moved-from socket holds no descriptor; the moved-to one keeps it.
  DatagramSocket moved = std::move(other.value());
  EXPECT_EQ(other.value().fd(), -1);  // NOLINT(bugprone-use-after-move): that is the point
  EXPECT_GE(moved.fd(), 0);
}

}  // namespace
}  // namespace commap::hal
