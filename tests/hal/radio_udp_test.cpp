// Two (and three) real UDP radios over loopback: multicast to the team on 127.0.0.1 and
// unicast, sender ids, own datagrams dropped, non-blocking receive, counters, no allocation.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <string>
#include <vector>

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/udp_radio.hpp"
#include "hal/radio_frame.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal {
namespace {

// A group and port of our own per process, so parallel test runs do not hear each other.
std::string test_group() { return "239.255.77." + std::to_string(1 + ::getpid() % 250); }
std::uint16_t test_port() { return static_cast<std::uint16_t>(40000 + ::getpid() % 20000); }

std::unique_ptr<UdpRadio> multicast_radio(int id, const Clock& clock) {
  UdpRadioConfig c;
  c.self_id = id;
  c.bind_address = test_group();
  c.port = test_port();
  c.destination = test_group();
  c.destination_port = test_port();
  c.multicast_interface = "127.0.0.1";
  auto r = UdpRadio::open(c, clock);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? std::move(r).value() : nullptr;
}

std::unique_ptr<UdpRadio> unicast_radio(int id, const Clock& clock) {
  UdpRadioConfig c;
  c.self_id = id;
  c.bind_address = "127.0.0.1";
  c.port = 0;
  c.destination = "127.0.0.1";
  c.destination_port = 9;  // set to the peer's port once it is known
  auto r = UdpRadio::open(c, clock);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? std::move(r).value() : nullptr;
}

// Loopback delivery is immediate in practice, but give the kernel a moment without spinning
// the test forever.
bool receive_within(Radio& r, ReceivedDatagram& out, const Clock& clock,
                    Nanos wait = 2 * kNanosPerSecond) {
  const Nanos deadline = clock.now() + wait;
  while (clock.now() < deadline) {
    if (r.receive(out)) return true;
    ::usleep(200);
  }
  return false;
}

TEST(RadioUdp, TwoRadiosOverLoopbackMulticastHearEachOther) {
  MonotonicClock clock;
  auto a = multicast_radio(1, clock);
  auto b = multicast_radio(2, clock);
  ASSERT_TRUE(a && b);
  const std::vector<std::uint8_t> hello = {'h', 'e', 'l', 'l', 'o'};
  ASSERT_EQ(a->send(hello), SendResult::kSent);
  auto got = std::make_unique<ReceivedDatagram>();
  ASSERT_TRUE(receive_within(*b, *got, clock));
  EXPECT_EQ(got->sender_id, 1);
  EXPECT_FALSE(got->signal_dbm.has_value());
  EXPECT_EQ(std::vector<std::uint8_t>(got->payload().begin(), got->payload().end()), hello);
  EXPECT_GT(got->stamp, 0);
  // A hears its own datagram through the multicast loop and drops it.
  EXPECT_FALSE(receive_within(*a, *got, clock, 100 * kNanosPerMilli));
  EXPECT_EQ(a->counters().own, 1u);
  EXPECT_EQ(a->counters().sent, 1u);
  EXPECT_EQ(b->counters().received, 1u);

  ASSERT_EQ(b->send(std::vector<std::uint8_t>(kMaxRadioPayload, 7)), SendResult::kSent);
  ASSERT_TRUE(receive_within(*a, *got, clock));
  EXPECT_EQ(got->sender_id, 2);
  EXPECT_EQ(got->size, kMaxRadioPayload);
}

TEST(RadioUdp, ThreeRadiosOnTheGroupAllHearOneBroadcast) {
  MonotonicClock clock;
  auto a = multicast_radio(10, clock);
  auto b = multicast_radio(11, clock);
  auto c = multicast_radio(12, clock);
  ASSERT_TRUE(a && b && c);
  ASSERT_EQ(a->send(std::vector<std::uint8_t>{42}), SendResult::kSent);
  auto got = std::make_unique<ReceivedDatagram>();
  ASSERT_TRUE(receive_within(*b, *got, clock));
  EXPECT_EQ(got->sender_id, 10);
  ASSERT_TRUE(receive_within(*c, *got, clock));
  EXPECT_EQ(got->sender_id, 10);
}

TEST(RadioUdp, UnicastPairAndEmptyReceiveDoesNotBlock) {
  MonotonicClock clock;
  auto a = unicast_radio(1, clock);
  auto b = unicast_radio(2, clock);
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(a->set_destination("127.0.0.1", b->bound_port()));
  ASSERT_TRUE(b->set_destination("127.0.0.1", a->bound_port()));
  auto got = std::make_unique<ReceivedDatagram>();
  const Nanos t0 = clock.now();
  EXPECT_FALSE(b->receive(*got));
  EXPECT_LT(clock.now() - t0, 50 * kNanosPerMilli);  // returned at once, nothing waiting
  ASSERT_EQ(a->send(std::vector<std::uint8_t>{1, 2}), SendResult::kSent);
  ASSERT_TRUE(receive_within(*b, *got, clock));
  EXPECT_EQ(got->sender_id, 1);
  ASSERT_EQ(b->send(std::vector<std::uint8_t>{3}), SendResult::kSent);
  ASSERT_TRUE(receive_within(*a, *got, clock));
  EXPECT_EQ(got->sender_id, 2);
}

TEST(RadioUdp, OversizeSendIsRefusedAndCounted) {
  MonotonicClock clock;
  auto a = unicast_radio(1, clock);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->send(std::vector<std::uint8_t>(kMaxRadioPayload + 1, 0)), SendResult::kTooLarge);
  EXPECT_EQ(a->counters().too_large, 1u);
  EXPECT_EQ(a->counters().sent, 0u);
}

TEST(RadioUdp, ForeignMalformedAndOversizeDatagramsAreDroppedAndCounted) {
  MonotonicClock clock;
  auto b = unicast_radio(2, clock);
  ASSERT_TRUE(b);
  const int raw = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(raw, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(b->bound_port());
  ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  auto send_raw = [&](const std::vector<std::uint8_t>& d) {
    ASSERT_EQ(::sendto(raw, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(d.size()));
  };
  send_raw({'n', 'o', 't', ' ', 'a', ' ', 'f', 'r', 'a', 'm', 'e'});
  send_raw(std::vector<std::uint8_t>(kMaxRadioFrame + 50, 'C'));
  send_raw({'C', 'R', 1, 0, 5, 0, 1, 0, 77});  // a good frame from robot 5 last
  auto got = std::make_unique<ReceivedDatagram>();
  ASSERT_TRUE(receive_within(*b, *got, clock));
  EXPECT_EQ(got->sender_id, 5);
  EXPECT_EQ(got->size, 1u);
  EXPECT_EQ(b->counters().malformed, 1u);
  EXPECT_EQ(b->counters().truncated, 1u);
  ::close(raw);
}

// A receive queue that overflows (the loop read too slowly, or a flood) loses datagrams in the
// kernel: SO_RXQ_OVFL tells how many, and every one sent is either received or counted.
TEST(RadioUdp, AFullReceiveQueueIsCountedAsKernelDrops) {
  MonotonicClock clock;
  UdpRadioConfig c;
  c.self_id = 2;
  c.bind_address = "127.0.0.1";
  c.port = 0;
  c.destination = "127.0.0.1";
  c.destination_port = 9;
  c.receive_buffer_bytes = 4096;  // the kernel's floor is a few datagrams
  auto opened = UdpRadio::open(c, clock);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  UdpRadio& b = *opened.value();
  const int raw = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(raw, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(b.bound_port());
  ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  std::vector<std::uint8_t> frame(kMaxRadioFrame);
  const std::vector<std::uint8_t> payload(1000, 7);
  frame.resize(encode_radio_frame(5, payload, frame));
  ASSERT_GT(frame.size(), 0u);
  auto got = std::make_unique<ReceivedDatagram>();
  std::uint64_t received = 0;
  constexpr int kFlood = 200;
  for (int i = 0; i < kFlood; ++i)
    ASSERT_EQ(::sendto(raw, frame.data(), frame.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(frame.size()));
  while (b.receive(*got)) ++received;
  // One more, after the queue drained: it carries the whole count.
  ASSERT_EQ(::sendto(raw, frame.data(), frame.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
            static_cast<ssize_t>(frame.size()));
  ASSERT_TRUE(receive_within(b, *got, clock));
  ++received;
  EXPECT_GT(b.counters().queue_full, 0u);
  EXPECT_LT(received, static_cast<std::uint64_t>(kFlood));
  EXPECT_EQ(received + b.counters().queue_full, static_cast<std::uint64_t>(kFlood + 1));
  EXPECT_EQ(b.counters().received, received);
  ::close(raw);
}

TEST(RadioUdp, SendAndReceiveDoNotAllocate) {
  MonotonicClock clock;
  auto a = unicast_radio(1, clock);
  auto b = unicast_radio(2, clock);
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(a->set_destination("127.0.0.1", b->bound_port()));
  auto got = std::make_unique<ReceivedDatagram>();
  const std::vector<std::uint8_t> payload(200, 3);
  int received = 0;
  {
    test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
    for (int i = 0; i < 50; ++i) {
      ASSERT_EQ(a->send(payload), SendResult::kSent);
      while (b->receive(*got)) ++received;
    }
    EXPECT_EQ(wire.violations(), 0u);
  }
  while (received < 50 && receive_within(*b, *got, clock)) ++received;
  EXPECT_EQ(received, 50);
}

TEST(RadioUdp, BadConfigurationIsAClearError) {
  MonotonicClock clock;
  UdpRadioConfig c;
  c.destination = "team.local";
  auto r = UdpRadio::open(c, clock);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "radio: destination 'team.local' is not a numeric IPv4 address");
  c.destination = "239.1.2.3";
  r = UdpRadio::open(c, clock);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("needs multicast_interface"), std::string::npos) << r.error().message;
  c = UdpRadioConfig{};
  c.self_id = 70000;
  r = UdpRadio::open(c, clock);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("16-bit"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace commap::hal
