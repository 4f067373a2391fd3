// An honest pose: a feedback gap while the base drove (the firmware stopped, as SIGSTOP does;
// the Kobuki kept its last setpoint) latches "pose lost": the base stands, no reading is taken
// or given, the report says why; a gap while standing, or a short loss of the serial link while
// standing, keeps the pose (the base did not move) and comes back by itself.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "firmware/wire/auth.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/radio.hpp"
#include "tests/firmware/team_harness.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::firmware {
namespace {

using testing::Team;
using testing::TeamOptions;

double error_m(Team& team, int i) {
  const Pose2 t = team.true_pose(i), p = team.node(i).pose();
  return std::hypot(t.x - p.x, t.y - p.y);
}

double speed(Team& team, int i) {
  return std::max(std::fabs(team.emulator(i).left_speed_m_s()), std::fabs(team.emulator(i).right_speed_m_s()));
}

std::string report(const Node& n) {
  char buf[16384] = {};
  std::FILE* f = ::fmemopen(buf, sizeof buf - 1, "w");
  n.write_report(f);
  std::fclose(f);
  return buf;
}

TEST(PoseLost, AGapWhileDrivingLatchesLostStopsTheBaseAndTheReadings) {
  TeamOptions o;
  o.minutes = 5.0;
  Team team(o);
  // Until the follower drives straight at cruise speed.
  for (int k = 0; k < 50 * 120 && !(speed(team, 1) > 0.3 && team.node(1).mode() == Mode::kDriving); ++k) team.step();
  ASSERT_GT(speed(team, 1), 0.3) << "the follower never drove";
  EXPECT_FALSE(team.node(1).pose_lost());
  EXPECT_LT(error_m(team, 1), 0.05);
  // 5 s stopped: the base drives on, blind. The loss, its latch and its refusals are loop code:
  // no allocation.
  std::uint64_t allocations = 0;
  {
    test::HeapTripwire wire;
    team.set_paused(1, true);
    team.run_seconds(5.0);
    team.set_paused(1, false);
    team.run_seconds(1.0);
    allocations += wire.violations();
  }
  const Node& n = team.node(1);
  ASSERT_TRUE(n.pose_lost()) << report(n);
  EXPECT_NE(std::string(n.pose_lost_cause()).find("feedback gap while the base drove"), std::string::npos);
  EXPECT_EQ(n.counters().pose_lost, 1u);
  EXPECT_GT(error_m(team, 1), 1.0) << "the gap hid no motion: the test shows nothing";
  EXPECT_EQ(speed(team, 1), 0.0) << "a robot that does not know where it is must stand";
  const std::uint64_t taken = n.counters().readings_taken;
  {
    test::HeapTripwire wire;
    team.run_seconds(20.0);
    allocations += wire.violations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(n.pose_lost());
  EXPECT_EQ(n.counters().readings_taken, taken) << "readings at a pose that is not where it is";
  EXPECT_GT(n.counters().replies_withheld, 0u);
  EXPECT_EQ(speed(team, 1), 0.0);
  const std::string r = report(n);
  EXPECT_NE(r.find("mode pose lost (mission step "), std::string::npos) << r;
  EXPECT_NE(r.find("POSE LOST: a feedback gap"), std::string::npos) << r;
  EXPECT_EQ(r.find("mode driving"), std::string::npos) << r;
  EXPECT_NE(r.find("pose: lost 1, back 0"), std::string::npos) << r;
  // The leader, whose pose is fine, took no reading from the lost follower's silence either.
  EXPECT_FALSE(team.node(0).pose_lost());
}

TEST(PoseLost, AGapOrASerialLossWhileStandingKeepsThePose) {
  TeamOptions o;
  o.minutes = 5.0;
  Team team(o);
  team.run_seconds(0.5);  // the follower waits for its first directive, standing
  ASSERT_EQ(team.node(1).mode(), Mode::kWaiting);
  ASSERT_EQ(speed(team, 1), 0.0);
  team.set_paused(1, true);
  team.run_seconds(3.0);
  team.set_paused(1, false);
  team.run_seconds(1.0);
  EXPECT_FALSE(team.node(1).pose_lost()) << report(team.node(1));
  EXPECT_LT(error_m(team, 1), 0.05);
  // The serial cable out for 2 s: lost while there is no odometry, back after it returns.
  team.pipe(1).unplug();
  team.run_seconds(2.0);
  EXPECT_TRUE(team.node(1).pose_lost());
  EXPECT_NE(std::string(team.node(1).pose_lost_cause()).find("no odometry from the base"), std::string::npos);
  // The report names the cause, the base, before the mission's step.
  const std::string down = report(team.node(1));
  EXPECT_NE(down.find("mode base down (mission step "), std::string::npos) << down;
  EXPECT_NE(down.find("), BASE DOWN: serial port down: emulator pipe: unplugged, "), std::string::npos) << down;
  team.pipe(1).replug();
  team.run_seconds(2.0);
  EXPECT_FALSE(team.node(1).pose_lost()) << report(team.node(1));
  EXPECT_EQ(team.node(1).counters().pose_lost, 1u);
  EXPECT_EQ(team.node(1).counters().pose_back, 1u);
  EXPECT_LT(error_m(team, 1), 0.05);
  const std::string up = report(team.node(1));
  EXPECT_EQ(up.find("BASE DOWN"), std::string::npos) << up;
  EXPECT_EQ(up.find("POSE LOST"), std::string::npos) << up;
}

}  // namespace
}  // namespace commap::firmware

namespace commap::firmware {
namespace {

// Gaps the counters can bridge (up to the driver's bridge gap of 2.5 s, hal/README.md "Base
// driver": the 16-bit encoders cannot wrap, the gyro heading is unwrapped by the wheels): the
// samples after it carry the motion, and the pose stays. 0.8 s is under the driver's resync gap
// (1 s), 2 s over it: the base's version is asked again but its counters are kept.
void expect_bridged(double gap_s) {
  TeamOptions o;
  o.minutes = 5.0;
  Team team(o);
  for (int k = 0; k < 50 * 120 && !(speed(team, 1) > 0.3 && team.node(1).mode() == Mode::kDriving); ++k) team.step();
  ASSERT_GT(speed(team, 1), 0.3) << "the follower never drove";
  const Pose2 before = team.true_pose(1);
  team.set_paused(1, true);
  team.run_seconds(gap_s);
  team.set_paused(1, false);
  const Pose2 after = team.true_pose(1);
  ASSERT_GT(std::hypot(after.x - before.x, after.y - before.y), 0.2 * gap_s) << "the gap hid no motion";
  team.run_seconds(0.5);
  EXPECT_FALSE(team.node(1).pose_lost()) << report(team.node(1));
  EXPECT_EQ(team.node(1).counters().pose_back, team.node(1).counters().pose_lost);
  EXPECT_LT(error_m(team, 1), 0.05);
}

TEST(PoseLost, AShortGapWhileDrivingIsBridged) { expect_bridged(0.8); }
TEST(PoseLost, ATwoSecondGapWhileDrivingIsBridged) { expect_bridged(2.0); }

}  // namespace
}  // namespace commap::firmware

namespace commap::firmware {
namespace {

// The facts in robot `sender`'s last state message, as a teammate hears them (-1: none heard):
// `listener` is held for 1.2 s (a state goes out every second) and its radio read here instead.
int heard_facts(Team& team, int listener, int sender) {
  team.set_paused(listener, true);
  team.run_seconds(1.2);
  team.set_paused(listener, false);
  team.medium().settle(listener);
  const wire::TeamKey key =
      wire::TeamKey::from_hex("00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff").value();
  wire::ReplayWindow window;
  wire::WireCounters counters;
  auto d = std::make_unique<hal::ReceivedDatagram>();
  int facts = -1;
  while (team.medium().radio(listener).receive(*d)) {
    const wire::Decoded m = wire::decode(d->payload(), key, window, counters, d->sender_id);
    if (!m.ok()) continue;
    if (m.value().sender == sender && m.value().type() == wire::MsgType::kState)
      facts = std::get<wire::StateMsg>(m.value().body).facts;
  }
  return facts;
}

// What the team sees: a lost robot's state messages say it is stopped (it stands), not driving.
TEST(PoseLost, ATeammateHearsALostRobotAsStopped) {
  TeamOptions o;
  o.minutes = 5.0;
  Team team(o);
  for (int k = 0; k < 50 * 120 && !(speed(team, 1) > 0.3 && team.node(1).mode() == Mode::kDriving); ++k) team.step();
  ASSERT_GT(speed(team, 1), 0.3) << "the follower never drove";
  EXPECT_EQ(heard_facts(team, 0, 1), 0) << "a driving follower says no fact";
  team.set_paused(1, true);
  team.run_seconds(5.0);
  team.set_paused(1, false);
  team.run_seconds(1.0);
  ASSERT_TRUE(team.node(1).pose_lost()) << report(team.node(1));
  ASSERT_EQ(team.node(1).mode(), Mode::kDriving) << "the mission's step is what the test shows apart";
  EXPECT_EQ(heard_facts(team, 0, 1), wire::StateFacts::kStopped);
}

// The node's own facts replace the mission's when the robot stands for good: the mission time
// over (finished; a lost one: stopped, above); teammates place a silent one there for up to 60 s.
// A halted robot sends no state at all.
TEST(NodeState, AFinishedRobotIsHeardFinishedAndAHaltedOneNotAtAll) {
  TeamOptions o;
  o.minutes = 0.5;
  Team team(o);
  team.run_seconds(10.0);
  const int before = heard_facts(team, 0, 1);
  ASSERT_GE(before, 0) << "no state heard";
  EXPECT_EQ(before & (wire::StateFacts::kStopped | wire::StateFacts::kFinished), 0) << before;
  team.run_seconds(25.0);
  ASSERT_EQ(team.node(0).mode(), Mode::kFinished);
  EXPECT_EQ(heard_facts(team, 1, 0), wire::StateFacts::kFinished);
  team.node(1).halt();
  EXPECT_EQ(heard_facts(team, 0, 1), -1);
}

}  // namespace
}  // namespace commap::firmware
