// Whole missions of Nodes over the simulated board (tests/firmware/team_harness.hpp): PM and
// RAND end to end, relay convergence, lost links and backups, deadlines, safety stops, a
// corrupted base stream through the whole loop, and no allocation after initialisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "estimation/comm_map.hpp"
#include "tests/firmware/team_harness.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::firmware {
namespace {

using testing::Team;
using testing::TeamOptions;

std::set<std::uint64_t> keys(const Node& n) {
  std::set<std::uint64_t> k;
  for (const estimation::Reading& r : n.readings()) k.insert(estimation::reading_key(r.robot, r.seq));
  return k;
}

TEST(Mission, TwoRobotPmMissionMeasuresPlansAndShares) {
  TeamOptions o;
  o.minutes = 4.0;
  Team team(o);
  team.run_seconds(4.0 * 60 + 10);
  Node& leader = team.node(0);
  Node& follower = team.node(1);
  EXPECT_EQ(leader.role(), Role::kLeader);
  EXPECT_EQ(follower.role(), Role::kFollower);
  EXPECT_EQ(leader.mode(), Mode::kFinished);
  EXPECT_EQ(follower.mode(), Mode::kFinished);
  // Polled every 3 s for 4 minutes, each robot: most polls answered.
  EXPECT_GT(leader.counters().readings_taken, 40u);
  EXPECT_GT(follower.counters().readings_taken, 40u);
  EXPECT_GE(leader.counters().plans, 2u);
  EXPECT_GE(leader.counters().directives_acked, 2u);
  // Planned only once the follower answered a probe or a poll within 2.5 s: every directive acked
  // (but one still in flight at the end).
  EXPECT_GT(leader.counters().probes_sent, 0u);
  EXPECT_GE(leader.counters().directives_acked + 1, leader.counters().directives_sent);
  EXPECT_EQ(leader.counters().directives_given_up, 0u);
  EXPECT_GT(follower.counters().acks_repeated, 0u);
  EXPECT_GT(leader.distance_m(), 10.0);
  EXPECT_GT(follower.distance_m(), 10.0);
  // Relay convergence: both hold the same readings, each once.
  const auto a = keys(leader), b = keys(follower);
  EXPECT_EQ(a.size(), leader.readings().size());
  EXPECT_EQ(b.size(), follower.readings().size());
  EXPECT_EQ(a, b);
  ASSERT_NE(leader.map(), nullptr);
  EXPECT_EQ(follower.map(), nullptr);  // only leaders hold a GP
  EXPECT_TRUE(leader.map()->ready());
  EXPECT_EQ(leader.counters().datagrams_rejected, 0u);
  // The estimate the robots drove on stays close to the truth.
  for (int i = 0; i < 2; ++i) {
    const Pose2 t = team.true_pose(i), e = team.node(i).pose();
    EXPECT_LT(std::hypot(t.x - e.x, t.y - e.y), 0.3) << "robot " << i;
  }
}

TEST(Mission, RandRobotsDriveIndependentlyAndPoll) {
  TeamOptions o;
  o.strategy = Strategy::kRand;
  o.minutes = 3.0;
  Team team(o);
  team.run_seconds(3.0 * 60 + 5);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(team.node(i).role(), Role::kSolo);
    EXPECT_GT(team.node(i).distance_m(), 20.0);
    EXPECT_GE(team.node(i).counters().destinations, 1u);
    EXPECT_EQ(team.node(i).counters().plans, 0u);  // a destination is not a plan
    EXPECT_EQ(team.node(i).map(), nullptr);
  }
  EXPECT_GT(team.node(0).readings().size(), 30u);
  EXPECT_EQ(keys(team.node(0)), keys(team.node(1)));
}

// Waits until robot i is in mode m (or the time is up); true when it got there.
bool wait_for(Team& team, int i, Mode m, double max_s) {
  for (int k = 0; k < static_cast<int>(max_s * 50); ++k) {
    if (team.node(i).mode() == m) return true;
    team.step();
  }
  return team.node(i).mode() == m;
}

TEST(Mission, LostLinkGoesToBackupsAndReconnects) {
  TeamOptions o;
  o.minutes = 20.0;
  Team team(o);
  ASSERT_TRUE(wait_for(team, 1, Mode::kDriving, 60));
  // Everyone goes out of range: the follower hears nothing and goes to its backup; the leader
  // misses the deadline, or at its target gives up on the silent follower, and goes to its own.
  team.set_blackout(true);
  ASSERT_TRUE(wait_for(team, 1, Mode::kBackup, 600));
  ASSERT_TRUE(wait_for(team, 0, Mode::kBackup, 600));
  EXPECT_GE(team.node(0).counters().deadlines_missed + team.node(0).counters().follower_silences, 1u);
  EXPECT_GE(team.node(1).counters().backups_taken, 1u);
  const std::uint64_t plans = team.node(0).counters().plans;
  // Links back: they reconnect and the leader plans again.
  team.set_blackout(false);
  ASSERT_TRUE(wait_for(team, 0, Mode::kDriving, 120));
  EXPECT_GT(team.node(0).counters().plans, plans);
  ASSERT_TRUE(wait_for(team, 1, Mode::kDriving, 30));
}

TEST(Mission, FollowerGivesUpOnASilentLeader) {
  TeamOptions o;
  o.minutes = 20.0;
  Team team(o);
  ASSERT_TRUE(wait_for(team, 1, Mode::kDriving, 60));
  team.kill(0);
  ASSERT_TRUE(wait_for(team, 1, Mode::kBackup, 120));
  EXPECT_TRUE(team.node(1).counters().leader_silences >= 1 || team.node(1).counters().deadlines_missed >= 1);
  EXPECT_EQ(team.node(0).mode(), Mode::kStopped);
}

// Links only within 8 m: the planned pairs (up to 50 m apart) arrive out of touch and both go
// to backups that the seed's rule (a third of the range) puts up to 17 m apart, also out of
// touch. Both would wait there for good; the leader goes to find its follower instead.
TEST(Mission, LeaderFindsItsFollowerWhenTheBackupsAreOutOfTouch) {
  TeamOptions o;
  o.minutes = 16.0;
  o.range_m = 8.0;
  Team team(o);
  team.run_seconds(16.0 * 60);
  const NodeCounters& l = team.node(0).counters();
  const NodeCounters& f = team.node(1).counters();
  EXPECT_GE(l.backups_taken, 1u);
  EXPECT_GE(l.partner_searches, 1u);
  EXPECT_GE(l.plans, 4u);
  // Every directive acked or given up, and the pair kept working: most of the time driving.
  EXPECT_EQ(l.directives_acked + l.directives_given_up + (team.node(0).mode() == Mode::kDirective ? 1u : 0u),
            l.directives_sent);
  const TimeSplit& tl = team.node(0).time_split();
  const TimeSplit& tf = team.node(1).time_split();
  EXPECT_GT(tl.driving_s, 0.4 * 16 * 60) << "at backup " << tl.at_backup_s << " s, waiting " << tl.waiting_partner_s;
  EXPECT_GT(tf.driving_s, 0.4 * 16 * 60) << "at backup " << tf.at_backup_s << " s, waiting " << tf.waiting_partner_s;
  (void)f;
}

// The leader's planning takes 60 s here, longer than the slack of a deadline met early: the
// follower, at its target and in touch with a leader that says it is replanning, waits for the
// directive instead of leaving for its backup at the old deadline.
TEST(Mission, FollowerWaitsForALeaderThatReplans) {
  TeamOptions o;
  o.minutes = 12.0;
  o.job_cost_s = 60.0;
  o.ideal_links = true;  // this is about the deadline, not a link near the cutoff
  Team team(o);
  team.run_seconds(12.0 * 60);
  const NodeCounters& l = team.node(0).counters();
  const NodeCounters& f = team.node(1).counters();
  EXPECT_GE(l.replans_connected, 2u);
  EXPECT_EQ(f.backups_taken, 0u) << "deadlines missed " << f.deadlines_missed;
  EXPECT_EQ(l.directives_given_up, 0u);
  EXPECT_EQ(l.directives_acked, l.directives_sent - (team.node(0).mode() == Mode::kDirective ? 1u : 0u));
  // Every second of the mission is in one bucket.
  for (int i = 0; i < 2; ++i) {
    const TimeSplit& t = team.node(i).time_split();
    const double sum = t.driving_s + t.planning_s + t.waiting_partner_s + t.at_backup_s + t.safety_s + t.no_pose_s;
    EXPECT_NEAR(sum, 12.0 * 60, 1.0) << "robot " << i;
  }
  EXPECT_GT(team.node(0).time_split().planning_s, 100.0);
}

TEST(Mission, DeadlineIsTheLongerArrivalPlusTolerance) {
  TeamOptions o;
  o.minutes = 20.0;
  Team team(o);
  ASSERT_TRUE(wait_for(team, 0, Mode::kDriving, 60));
  // Both reach their targets before the deadline and replan connected.
  const std::uint64_t plans = team.node(0).counters().plans;
  ASSERT_TRUE(wait_for(team, 0, Mode::kPlanning, 400));
  EXPECT_EQ(team.node(0).counters().deadlines_missed, 0u);
  EXPECT_GE(team.node(0).counters().replans_connected, 1u);
  EXPECT_EQ(team.node(0).counters().plans, plans);
}

TEST(Mission, BumperStopsTheBaseAtOnce) {
  TeamOptions o;
  o.strategy = Strategy::kRand;
  Team team(o);
  team.run_seconds(20);
  ASSERT_GT(std::fabs(team.emulator(0).left_speed_m_s()) + std::fabs(team.emulator(0).right_speed_m_s()), 0.05);
  team.emulator(0).set_bumper(1);
  team.run_seconds(0.1);  // the next feedback frame, the safety task, the next command
  EXPECT_EQ(team.emulator(0).left_speed_m_s(), 0.0);
  EXPECT_EQ(team.emulator(0).right_speed_m_s(), 0.0);
  EXPECT_EQ(team.node(0).counters().safety_stops, 1u);
  team.run_seconds(2);
  EXPECT_EQ(team.emulator(0).left_speed_m_s(), 0.0);
  team.emulator(0).set_bumper(0);
  team.run_seconds(2);
  EXPECT_GT(std::fabs(team.emulator(0).left_speed_m_s()) + std::fabs(team.emulator(0).right_speed_m_s()), 0.0);
}

TEST(Mission, CorruptedBaseStreamIsNotDrivenOn) {
  // 1 % of the base's bytes with a flipped bit, through the driver, the pose estimate and the
  // mission: the 8-bit checksum lets some corrupted frames through; the robots must still know
  // where they are.
  TeamOptions o;
  o.strategy = Strategy::kRand;
  o.minutes = 3.0;
  o.faults.bit_flip_per_byte = 0.01;
  Team team(o);
  team.run_seconds(3.0 * 60);
  for (int i = 0; i < 2; ++i) {
    const Pose2 t = team.true_pose(i), e = team.node(i).pose();
    EXPECT_GT(team.node(i).distance_m(), 15.0);
    EXPECT_LT(std::hypot(t.x - e.x, t.y - e.y), 0.5) << "robot " << i;
  }
}

TEST(Mission, NoAllocationAfterInitialisation) {
  TeamOptions o;
  o.minutes = 2.0;
  o.robots = 4;
  Team team(o);
  team.step();
  std::uint64_t violations = 0;
  {
    test::HeapTripwire wire;
    team.run_seconds(2.0 * 60 + 5);
    violations = wire.violations();
  }
  EXPECT_EQ(violations, 0u);
  EXPECT_GE(team.node(0).counters().plans, 1u);
  EXPECT_GT(team.node(0).readings().size(), 20u);
  // Relay convergence in a team of four, through whoever is in range: every robot ends with the
  // same readings, each once.
  for (int i = 1; i < 4; ++i) EXPECT_EQ(keys(team.node(i)), keys(team.node(0))) << "robot " << i;
  for (int i = 0; i < 4; ++i) EXPECT_EQ(keys(team.node(i)).size(), team.node(i).readings().size());
}

}  // namespace
}  // namespace commap::firmware

namespace commap::firmware {
namespace {

TEST(Mission, RobotsStayOutOfTheWalls) {
  // The emulator simulates no contact: a path follower that cut corners would drive through
  // walls unnoticed. Paths keep a robot radius from the walls; following them must too.
  for (const char* env : {"office", "cluttered"}) {
    testing::TeamOptions o;
    o.env = env;
    o.robots = 4;
    o.minutes = 3.0;
    testing::Team team(o);
    int inside = 0, samples = 0;
    for (int k = 0; k < 3 * 60 * 50; ++k) {
      team.step();
      if (k % 10 != 0) continue;
      for (int i = 0; i < team.size(); ++i) {
        const Pose2 p = team.true_pose(i);
        ++samples;
        if (team.grid().is_occupied(team.grid().cell_of({p.x, p.y}))) ++inside;
      }
    }
    EXPECT_EQ(inside, 0) << env << ": " << inside << " of " << samples << " samples inside a wall";
    EXPECT_GT(team.node(0).distance_m(), 20.0) << env;
  }
}

}  // namespace
}  // namespace commap::firmware
