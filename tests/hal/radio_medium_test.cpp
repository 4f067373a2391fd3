// The simulated radio medium and the fake RSSI source: delivery only over links the model
// gives, loss and delay in virtual time, fixed queues with overflow counts, determinism from the
// seed, and the RSSI source reporting the very signal the radio delivered.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "hal/fake/fake_rssi.hpp"
#include "hal/fake/radio_medium.hpp"
#include "hal/fake/virtual_clock.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal::fake {
namespace {

// Robots on a line, 10 m apart; signal falls 2 dB per metre from -40 dBm, no link under -93.
// Asymmetric by a per-sender offset, and optionally different on every call (noise), as the
// simulator's model is.
class LineModel final : public LinkModel {
 public:
  std::optional<double> signal_dbm(int from, int to) const override {
    ++calls;
    const double d = 10.0 * std::abs(from - to);
    const double s = -40.0 - 2.0 * d + 0.5 * from + (noisy ? 0.1 * static_cast<double>(calls % 7) : 0.0);
    if (s < -93.0) return std::nullopt;
    return s;
  }
  mutable long calls = 0;
  bool noisy = false;
};

std::vector<std::uint8_t> bytes(std::initializer_list<std::uint8_t> b) { return b; }

struct Rig {
  LineModel model;
  VirtualClock clock;
  std::unique_ptr<RadioMedium> medium;
  explicit Rig(int robots, MediumConfig c = {}) {
    medium = std::make_unique<RadioMedium>(robots, model, clock, c);
  }
};

TEST(RadioMedium, DeliversOnlyWhereTheLinkExistsAfterTheDelay) {
  MediumConfig c;
  c.delay_min = c.delay_max = 5 * kNanosPerMilli;
  Rig rig(4, c);  // robots at 0, 10, 20, 30 m: 0 reaches 1 (-60) and 2 (-80), not 3 (-100)
  ASSERT_EQ(rig.medium->radio(0).send(bytes({1, 2, 3})), SendResult::kSent);
  ReceivedDatagram got;
  EXPECT_FALSE(rig.medium->radio(1).receive(got));  // still in the air
  rig.clock.advance(5 * kNanosPerMilli);
  ASSERT_TRUE(rig.medium->radio(1).receive(got));
  EXPECT_EQ(got.sender_id, 0);
  EXPECT_EQ(got.signal_dbm, -60.0);
  EXPECT_EQ(got.stamp, 5 * kNanosPerMilli);
  EXPECT_EQ(std::vector<std::uint8_t>(got.payload().begin(), got.payload().end()), bytes({1, 2, 3}));
  ASSERT_TRUE(rig.medium->radio(2).receive(got));
  EXPECT_EQ(got.signal_dbm, -80.0);
  EXPECT_FALSE(rig.medium->radio(3).receive(got));
  EXPECT_FALSE(rig.medium->radio(0).receive(got));  // no echo of our own datagram
  EXPECT_EQ(rig.medium->counters().no_link, 1u);
  EXPECT_EQ(rig.medium->counters().queued, 2u);
  EXPECT_EQ(rig.medium->radio(0).counters().sent, 1u);
  EXPECT_EQ(rig.medium->radio(1).counters().received, 1u);
}

TEST(RadioMedium, LinksAreAsymmetricWhenTheModelIs) {
  Rig rig(2);
  rig.medium->radio(0).send(bytes({0}));
  rig.medium->radio(1).send(bytes({1}));
  rig.clock.advance(kNanosPerSecond);
  ReceivedDatagram got;
  ASSERT_TRUE(rig.medium->radio(1).receive(got));
  EXPECT_EQ(got.signal_dbm, -60.0);
  ASSERT_TRUE(rig.medium->radio(0).receive(got));
  EXPECT_EQ(got.signal_dbm, -59.5);
}

TEST(RadioMedium, DeliveryIsInArrivalOrderWithRandomDelays) {
  MediumConfig c;
  c.delay_min = 1 * kNanosPerMilli;
  c.delay_max = 50 * kNanosPerMilli;
  c.seed = 7;
  Rig rig(2, c);
  for (std::uint8_t i = 0; i < 20; ++i) rig.medium->radio(0).send(bytes({i}));
  rig.clock.advance(kNanosPerSecond);
  ReceivedDatagram got;
  Nanos last = 0;
  int n = 0;
  bool reordered = false;
  std::uint8_t prev = 0;
  while (rig.medium->radio(1).receive(got)) {
    EXPECT_GE(got.stamp, last);
    EXPECT_GE(got.stamp, c.delay_min);
    EXPECT_LE(got.stamp, c.delay_max);
    if (n > 0 && got.data[0] < prev) reordered = true;
    prev = got.data[0];
    last = got.stamp;
    ++n;
  }
  EXPECT_EQ(n, 20);
  EXPECT_TRUE(reordered) << "random delays should reorder some of 20 datagrams";
}

TEST(RadioMedium, LossIsNearItsProbabilityAndDeterministicFromTheSeed) {
  auto run = [](std::uint64_t seed) {
    MediumConfig c;
    c.loss = 0.3;
    c.seed = seed;
    c.queue_capacity = 2000;
    Rig rig(2, c);
    std::vector<std::uint8_t> pattern;
    for (int i = 0; i < 1000; ++i) rig.medium->radio(0).send(bytes({static_cast<std::uint8_t>(i % 256)}));
    rig.clock.advance(kNanosPerSecond);
    ReceivedDatagram got;
    while (rig.medium->radio(1).receive(got)) pattern.push_back(got.data[0]);
    EXPECT_EQ(rig.medium->counters().lost + rig.medium->counters().queued, 1000u);
    return pattern;
  };
  const auto a = run(11);
  const auto b = run(11);
  const auto c = run(12);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // 700 expected; 4 standard deviations of a binomial(1000, 0.7) is about 58.
  EXPECT_NEAR(static_cast<double>(a.size()), 700.0, 58.0);
}

TEST(RadioMedium, FullQueueDropsAndCountsPerReceiver) {
  MediumConfig c;
  c.queue_capacity = 4;
  Rig rig(3, c);
  for (int i = 0; i < 6; ++i) rig.medium->radio(0).send(bytes({1}));
  EXPECT_EQ(rig.medium->counters().queue_full, 4u);  // 2 too many for each of robots 1 and 2
  EXPECT_EQ(rig.medium->queue_full(1), 2u);
  EXPECT_EQ(rig.medium->queue_full(2), 2u);
  rig.clock.advance(kNanosPerSecond);
  ReceivedDatagram got;
  int n = 0;
  while (rig.medium->radio(1).receive(got)) ++n;
  EXPECT_EQ(n, 4);
  // Room again after reading.
  rig.medium->radio(0).send(bytes({2}));
  EXPECT_EQ(rig.medium->queue_full(1), 2u);
}

TEST(RadioMedium, OversizePayloadIsRefused) {
  Rig rig(2);
  EXPECT_EQ(rig.medium->radio(0).send(std::vector<std::uint8_t>(kMaxRadioPayload + 1)),
            SendResult::kTooLarge);
  EXPECT_EQ(rig.medium->radio(0).counters().too_large, 1u);
  EXPECT_EQ(rig.medium->counters().transmissions, 0u);
}

TEST(FakeRssi, ReportsTheSignalTheRadioDelivered) {
  Rig rig(3);
  rig.model.noisy = true;  // every datagram gets a different signal
  FakeRssiSource rssi1(*rig.medium, 1, rig.clock);
  std::array<RssiReading, 4> out{};
  ASSERT_EQ(rssi1.poll(out), 0u);  // nothing heard yet
  ReceivedDatagram got;
  for (int round = 0; round < 10; ++round) {
    rig.medium->radio(0).send(bytes({1}));
    rig.medium->radio(2).send(bytes({2}));
    rig.clock.advance(10 * kNanosPerMilli);
    double from0 = 0, from2 = 0;
    while (rig.medium->radio(1).receive(got)) (got.sender_id == 0 ? from0 : from2) = *got.signal_dbm;
    const auto n = rssi1.poll(out);
    ASSERT_EQ(n, 2u);
    EXPECT_EQ(out[0].robot_id, 0);
    EXPECT_EQ(out[0].signal_dbm, from0) << "round " << round;
    EXPECT_EQ(out[1].robot_id, 2);
    EXPECT_EQ(out[1].signal_dbm, from2) << "round " << round;
    EXPECT_EQ(out[0].age, 9 * kNanosPerMilli);  // arrived 1 ms after sending, 10 ms ago
    EXPECT_EQ(out[0].mac, sim_mac(0));
    EXPECT_EQ(out[0].stamp, rig.clock.now());
  }
}

TEST(FakeRssi, HearsArrivalsEvenBeforeTheAppReadsThemAndExpires) {
  Rig rig(2);
  FakeRssiSource rssi(*rig.medium, 1, rig.clock, 60 * kNanosPerSecond);
  rig.medium->radio(0).send(bytes({1}));
  std::array<RssiReading, 2> out{};
  EXPECT_EQ(rssi.poll(out), 0u);  // in flight
  rig.clock.advance(kNanosPerMilli);
  ASSERT_EQ(rssi.poll(out), 1u);  // the card heard it; the app has not read it
  EXPECT_EQ(out[0].signal_dbm, -60.0);
  const auto q = rssi.query(sim_mac(0));
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(q->signal_dbm, -60.0);
  EXPECT_FALSE(rssi.query(sim_mac(5)).has_value());
  EXPECT_FALSE(rssi.query({1, 2, 3, 4, 5, 6}).has_value());
  rig.clock.advance(61 * kNanosPerSecond);
  EXPECT_EQ(rssi.poll(out), 0u);
}

TEST(FakeRssi, MacMapping) {
  EXPECT_EQ(sim_robot(sim_mac(0)), 0);
  EXPECT_EQ(sim_robot(sim_mac(300)), 300);
  EXPECT_EQ(sim_robot({0x02, 0, 0, 0, 0, 1}), kUnknownRobot);
}

TEST(RadioMedium, SendReceiveAndRssiPollDoNotAllocate) {
  MediumConfig c;
  c.loss = 0.1;
  c.delay_max = 3 * kNanosPerMilli;
  Rig rig(4, c);
  FakeRssiSource rssi(*rig.medium, 1, rig.clock);
  std::array<RssiReading, 4> out{};
  ReceivedDatagram got;
  const std::vector<std::uint8_t> payload(300, 1);
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  for (int i = 0; i < 200; ++i) {
    rig.medium->radio(i % 4).send(payload);
    rig.clock.advance(kNanosPerMilli);
    for (int r = 0; r < 4; ++r)
      while (rig.medium->radio(r).receive(got)) {
      }
    (void)rssi.poll(out);
  }
  EXPECT_EQ(wire.violations(), 0u);
}

}  // namespace
}  // namespace commap::hal::fake
