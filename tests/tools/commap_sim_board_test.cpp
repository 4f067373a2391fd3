// commap-sim's boards (tools/commap-sim/sim_board.hpp): the real Kobuki driver drives the
// emulator over the pipe and the robot moves in the map frame from its start; the noisy pose
// source; the links between true poses; the fleet's medium, loss, and a step loop that never
// allocates.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "planning/environments.hpp"
#include "tests/support/heap_tripwire.hpp"
#include "tools/commap-sim/sim_board.hpp"

namespace {

using namespace commap;
using namespace commap::sim;
using hal::kNanosPerMilli;

constexpr hal::Nanos kStep = 20 * kNanosPerMilli;

TEST(SimBoard, ComposeMapsTheEmulatorFrameOntoTheStart) {
  const Pose2 o{2.0, 3.0, std::numbers::pi / 2};
  const Pose2 p = compose(o, Pose2{1.0, 0.0, 0.5});
  EXPECT_NEAR(p.x, 2.0, 1e-12);
  EXPECT_NEAR(p.y, 4.0, 1e-12);
  EXPECT_NEAR(p.yaw, std::numbers::pi / 2 + 0.5, 1e-12);
}

TEST(SimBoard, TheKobukiDriverDrivesTheEmulatorThroughThePipe) {
  SimBoard b(0, Pose2{5.0, 5.0, std::numbers::pi / 2}, 0.0, 1);
  EXPECT_EQ(b.pose_source(), nullptr);  // dead reckoning without --pose-noise
  hal::Nanos t = 0;
  // Two seconds at 0.3 m/s, the setpoint refreshed every loop period as the firmware does.
  for (int i = 0; i < 100; ++i) {
    t += kStep;
    b.step(kStep);
    b.base().poll(t);
    b.base().set_velocity(0.3, 0.0, t);
  }
  const Pose2 p = b.true_pose();
  EXPECT_TRUE(b.base().state().streaming);
  EXPECT_NEAR(p.x, 5.0, 0.02);           // facing +y: moved along y
  EXPECT_GT(p.y, 5.0 + 0.3 * 2.0 * 0.7);  // the acceleration limits eat some of it
  EXPECT_LT(p.y, 5.0 + 0.3 * 2.0 + 0.01);
  EXPECT_GT(b.emulator().counters().base_controls, 50u);
}

TEST(SimBoard, NoisyPoseSourceReportsTheTruthPlusDeterministicNoise) {
  SimBoard a(1, Pose2{1.0, 2.0, 0.0}, 0.1, 42), b(1, Pose2{1.0, 2.0, 0.0}, 0.1, 42);
  ASSERT_NE(a.pose_source(), nullptr);
  double sx = 0.0, sxx = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const auto pa = a.pose_source()->pose(i * kStep), pb = b.pose_source()->pose(i * kStep);
    ASSERT_TRUE(pa && pb);
    EXPECT_EQ(pa->x, pb->x);
    EXPECT_EQ(pa->stamp, i * kStep);
    sx += pa->x - 1.0;
    sxx += (pa->x - 1.0) * (pa->x - 1.0);
  }
  EXPECT_NEAR(sx / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sxx / n), 0.1, 0.01);
  EXPECT_NEAR(a.pose_source()->pose(0)->covariance[0], 0.01, 1e-12);
}

struct Office {
  planning::LoadedMap map = planning::load_environment("office").value();
  hal::fake::SeedSignal sw{map.grid, hal::fake::paper_signal_params()};
};

TEST(SimBoard, LinksAreTheSignalBetweenTrueMapPosesAndSilentBeyondTheCutoff) {
  Office o;
  FleetSettings s;
  // Two robots 3 m apart in a corner, one 79 m away beyond many walls (5 sigma below the cutoff).
  s.starts = {Pose2{3.0, 3.0, 0.0}, Pose2{6.0, 3.0, 0.0}, Pose2{78.0, 28.0, 0.0}};
  SimFleet f(o.sw, s);
  const std::vector<std::unique_ptr<SimBoard>> none;
  SimLinks links(o.sw, none, 1);  // no boards: every pair unknown
  EXPECT_FALSE(links.signal_dbm(0, 1));
  // Through the fleet's medium: robot 0's datagram reaches robot 1 with about the mean signal.
  const double mean = o.sw.mean_dbm({3.0, 3.0}, {6.0, 3.0}, 0);
  ASSERT_LT(o.sw.mean_dbm({3.0, 3.0}, {78.0, 28.0}, 0), o.sw.params().cutoff_dbm - 5.0);
  double sum = 0.0;
  int heard = 0;
  for (int i = 0; i < 200; ++i) {
    const std::uint8_t payload[4] = {1, 2, 3, 4};
    (void)f.radio(0).send(payload);
    f.step(kStep);
    hal::ReceivedDatagram d;
    while (f.radio(1).receive(d)) {
      ASSERT_TRUE(d.signal_dbm);
      sum += *d.signal_dbm;
      ++heard;
    }
    EXPECT_FALSE(f.radio(2).receive(d));
  }
  ASSERT_GT(heard, 190);
  EXPECT_NEAR(sum / heard, mean, 0.3);
  EXPECT_GT(f.medium().counters().no_link, 150u);  // the far robot hears nothing
  // The fake RSSI source reports what robot 1 last heard from robot 0.
  hal::RssiReading r[4];
  const auto n = f.rssi(1).poll(r);
  ASSERT_TRUE(n);
  ASSERT_EQ(*n, 1u);
  EXPECT_EQ(r[0].robot_id, 0);
}

// SimLinks keeps each ordered pair's mean signal while both robots stand still: the readings
// must be what the world gives for the robots' positions now, drawn from the same noise stream,
// before and after a robot moves (here: its board replaced by one at another place).
TEST(SimBoard, LinksGiveTheWorldsReadingForTheRobotsPositionsNowAsTheyStandAndMove) {
  Office o;
  std::vector<std::unique_ptr<SimBoard>> boards;
  boards.push_back(std::make_unique<SimBoard>(0, Pose2{3.0, 3.0, 0.0}, 0.0, 1));
  boards.push_back(std::make_unique<SimBoard>(1, Pose2{6.0, 3.0, 0.0}, 0.0, 1));
  boards.push_back(std::make_unique<SimBoard>(2, Pose2{20.0, 8.0, 0.0}, 0.0, 1));
  SimLinks links(o.sw, boards, 9);
  hal::fake::NormalSource noise(9);  // the stream SimLinks draws from, in its order
  const auto expect = [&](int from, int to) {
    const Pose2 a = boards[static_cast<std::size_t>(from)]->true_pose(), b = boards[static_cast<std::size_t>(to)]->true_pose();
    const auto want = o.sw.reading({a.x, a.y}, {b.x, b.y}, from, noise);
    const auto got = links.signal_dbm(from, to);
    ASSERT_EQ(got.has_value(), want.has_value()) << from << " -> " << to;
    if (got) {
      EXPECT_EQ(*got, *want) << from << " -> " << to;
    }
  };
  for (int round = 0; round < 3; ++round) {
    for (int k = 0; k < 5; ++k) {
      expect(0, 1);
      expect(1, 0);
      expect(0, 2);
      expect(2, 1);
    }
    // Robot 1 moves (a new board at another place, as the fleet's would have driven there).
    boards[1] = std::make_unique<SimBoard>(1, Pose2{6.0 + 4.0 * (round + 1), 3.5, 0.0}, 0.0, 1);
  }
}

TEST(SimBoard, LossDropsEveryDatagramAtOne) {
  Office o;
  FleetSettings s;
  s.starts = {Pose2{30.0, 10.5, 0.0}, Pose2{31.0, 10.5, 0.0}};
  s.loss = 1.0;
  SimFleet f(o.sw, s);
  for (int i = 0; i < 50; ++i) {
    const std::uint8_t payload[1] = {7};
    (void)f.radio(0).send(payload);
    f.step(kStep);
    hal::ReceivedDatagram d;
    EXPECT_FALSE(f.radio(1).receive(d));
  }
  EXPECT_EQ(f.medium().counters().lost, 50u);
}

TEST(SimBoard, FleetStepsDrivesAndTalksWithoutAllocating) {
  Office o;
  FleetSettings s;
  s.starts = {Pose2{30.0, 10.5, 0.0}, Pose2{31.0, 10.5, 0.0}, Pose2{32.0, 10.5, 0.0}, Pose2{33.0, 10.5, 0.0}};
  s.pose_noise_m = 0.05;
  s.loss = 0.2;
  SimFleet f(o.sw, s);
  commap::test::HeapTripwire trip;
  for (int i = 0; i < 500; ++i) {
    f.step(kStep);
    for (int r = 0; r < f.robots(); ++r) {
      const hal::Nanos t = f.clock().now();
      f.board(r).base().poll(t);
      f.board(r).base().set_velocity(0.1, 0.05, t);
      (void)f.board(r).pose_source()->pose(t);
      const std::uint8_t payload[8] = {};
      (void)f.radio(r).send(payload);
      hal::ReceivedDatagram d;
      while (f.radio(r).receive(d)) {
      }
      hal::RssiReading rr[8];
      (void)f.rssi(r).poll(rr);
    }
  }
  EXPECT_EQ(trip.violations(), 0u);
  EXPECT_GT(f.medium().counters().lost, 0u);
  EXPECT_GT(f.board(0).true_pose().x, 30.5);
}

}  // namespace

namespace {

// What robot 1 hears from robot 0 over `steps` loop periods of one datagram each.
std::vector<double> heard(const commap::hal::fake::TrueSignal& sw, std::uint64_t seed, double loss, int steps) {
  FleetSettings s;
  s.starts = {Pose2{3.0, 3.0, 0.0}, Pose2{9.0, 3.0, 0.0}};
  s.loss = loss;
  s.seed = seed;
  SimFleet f(sw, s);
  std::vector<double> out;
  for (int i = 0; i < steps; ++i) {
    const std::uint8_t payload[2] = {1, 2};
    (void)f.radio(0).send(payload);
    f.step(kStep);
    hal::ReceivedDatagram d;
    while (f.radio(1).receive(d)) out.push_back(d.signal_dbm.value_or(0.0));
  }
  return out;
}

TEST(SimBoard, TheFleetIsDeterministicFromTheSeedAndLosesTheAskedFraction) {
  Office o;
  const auto a = heard(o.sw, 11, 0.3, 2000), b = heard(o.sw, 11, 0.3, 2000), c = heard(o.sw, 12, 0.3, 2000);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // 30 % lost: about 1400 of 2000 arrive (binomial sd about 20).
  EXPECT_GT(a.size(), 1300u);
  EXPECT_LT(a.size(), 1500u);
}

}  // namespace
