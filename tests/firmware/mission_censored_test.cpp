// Censored readings in whole missions over the simulated board (tests/firmware/team_harness.hpp):
// a teammate that goes out of range is silent to a poll, and while its last state is recent
// that silence is a censored reading (placed at its last position, at the link cutoff), relayed
// to every teammate once, fed to the leader's map; stale or unknown positions give none, and a
// reply that comes late is neither a reading nor a censored one.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "estimation/comm_map.hpp"
#include "tests/firmware/team_harness.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::firmware {
namespace {

using testing::Team;
using testing::TeamOptions;

std::set<std::uint64_t> keys(std::span<const estimation::Reading> rs) {
  std::set<std::uint64_t> k;
  for (const estimation::Reading& r : rs) k.insert(estimation::reading_key(r.robot, r.seq));
  return k;
}

// Runs the team for s seconds under the heap tripwire; adds its violations to `violations`.
void run_without_heap(Team& team, double s, std::uint64_t& violations) {
  test::HeapTripwire wire;
  team.run_seconds(s);
  violations += wire.violations();
}

// The censored reading robot i took last (the highest of its sequence), or null.
const estimation::Reading* last_own(const Node& n, int i) {
  const estimation::Reading* last = nullptr;
  for (const estimation::Reading& r : n.censored())
    if (r.robot == i && (last == nullptr || r.seq > last->seq)) last = &r;
  return last;
}

// Steps until robot i has sent one more poll (it is sent within the step that returns).
bool until_poll(Team& team, int i, double max_s) {
  const std::uint64_t polls = team.node(i).counters().polls_sent;
  for (int k = 0; k < static_cast<int>(max_s * 50); ++k) {
    team.step();
    if (team.node(i).counters().polls_sent > polls) return true;
  }
  return false;
}

double dist(Vec2 a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

TEST(CensoredReadings, ATeammateOutOfRangeIsCensoredWhileItsPlaceIsKnownAndRelayedOnceToAll) {
  TeamOptions o;
  o.strategy = Strategy::kRand;  // no planning pauses: every silence counts
  o.robots = 3;                  // RAND polls every 10 s in a team of 3
  o.minutes = 3.0;
  Team team(o);
  team.run_seconds(15.0);  // everyone has heard everyone's state
  std::uint64_t violations = 0;  // the loop allocates nothing on this path either
  {
    // Robot 2 drives out of range just after robot 0 polls: it does not hear the poll's reply
    // window out, and robot 0 last heard its state under a second ago.
    ASSERT_TRUE(until_poll(team, 0, 15.0));
    const Pose2 at0 = team.true_pose(0), at2 = team.true_pose(2);
    const NodeCounters before = team.node(0).counters();
    team.set_out_of_range(2, true);
    run_without_heap(team, 2.5, violations);  // the 2 s window closes
    const Node& n0 = team.node(0);
    ASSERT_EQ(n0.counters().censored_taken, before.censored_taken + 1);
    ASSERT_NE(last_own(n0, 0), nullptr);
    const estimation::Reading& c = *last_own(n0, 0);
    EXPECT_TRUE(c.censored);
    EXPECT_EQ(c.robot, 0);
    EXPECT_EQ(c.rssi_dbm, -93.0);  // the seed's cutoff, MissionLimits::link_cutoff_dbm
    // Source: robot 2's last state (under a second old at cruise speed); destination: robot 0
    // at the poll.
    EXPECT_LT(dist(c.pair.src, at2), 1.0);
    EXPECT_LT(dist(c.pair.dst, at0), 0.3);
    // One sequence with the readings: robot 0's own ids are 0..n-1 without a gap.
    std::set<std::uint32_t> own;
    for (const std::span<const estimation::Reading> rs : {n0.readings(), n0.censored()})
      for (const estimation::Reading& r : rs)
        if (r.robot == 0) own.insert(r.seq);
    ASSERT_FALSE(own.empty());
    EXPECT_EQ(*own.rbegin() + 1, own.size());
    for (const estimation::Reading& r : n0.readings()) EXPECT_FALSE(r.censored);

    // Away for 40 s: its last state grows stale (3 s), so later polls take no censored reading
    // of it; robot 1, still in range, gets robot 0's censored reading by relay; robot 2 cannot.
    const std::uint64_t taken = n0.counters().censored_taken;
    const std::uint64_t unplaced = n0.counters().censored_unplaced;
    const std::uint64_t key = estimation::reading_key(c.robot, c.seq);
    run_without_heap(team, 40.0, violations);
    EXPECT_GE(n0.counters().censored_unplaced, unplaced + 3);  // polls at +10, +20, +30 s
    EXPECT_EQ(n0.counters().censored_taken, taken) << "a censored reading placed at a stale position";
    EXPECT_EQ(keys(team.node(1).censored()).count(key), 1u);
    EXPECT_EQ(keys(team.node(2).censored()).count(key), 0u);

    // Back in range: everyone converges on the same readings and censored readings, each once.
    team.set_out_of_range(2, false);
    run_without_heap(team, 20.0, violations);
  }
  EXPECT_EQ(violations, 0u);
  const auto all = keys(team.node(0).censored());
  EXPECT_EQ(all.count(estimation::reading_key(0, team.node(0).censored().front().seq)), 1u);
  for (int i = 0; i < 3; ++i) {
    const Node& n = team.node(i);
    EXPECT_EQ(keys(n.censored()), all) << "robot " << i;
    EXPECT_EQ(keys(n.censored()).size(), n.censored().size()) << "robot " << i;
    EXPECT_EQ(keys(n.readings()), keys(team.node(0).readings())) << "robot " << i;
    for (const estimation::Reading& r : n.censored()) EXPECT_TRUE(r.censored);
    // Counted: its own, and each teammate's once as new (resends are duplicates).
    EXPECT_EQ(n.counters().censored_taken + n.counters().censored_relayed_in, n.censored().size()) << "robot " << i;
    std::size_t own = 0;
    for (const estimation::Reading& r : n.censored()) own += r.robot == i ? 1 : 0;
    EXPECT_EQ(own, n.counters().censored_taken) << "robot " << i;
  }
}

TEST(CensoredReadings, NoneForATeammateWhosePositionWasNeverKnown) {
  TeamOptions o;
  o.strategy = Strategy::kRand;
  o.minutes = 2.0;
  Team team(o);
  team.set_out_of_range(1, true);  // from the start: no state of it ever arrives
  team.run_seconds(60.0);
  for (int i = 0; i < 2; ++i) {
    const NodeCounters& c = team.node(i).counters();
    EXPECT_GE(c.polls_sent, 10u);
    EXPECT_EQ(c.censored_taken, 0u) << "robot " << i;
    EXPECT_EQ(c.readings_taken, 0u);
    EXPECT_GE(c.censored_unplaced, c.polls_sent - 1) << "robot " << i;  // the last window may be open
    EXPECT_TRUE(team.node(i).censored().empty());
  }
}

TEST(CensoredReadings, ALateReplyIsNeitherAReadingNorACensoredOne) {
  TeamOptions o;
  o.strategy = Strategy::kRand;
  o.minutes = 2.0;
  o.delay_min_s = 2.2;  // every reply arrives after the 2 s window; states keep coming meanwhile
  o.delay_max_s = 2.4;
  Team team(o);
  team.run_seconds(60.0);
  for (int i = 0; i < 2; ++i) {
    const NodeCounters& c = team.node(i).counters();
    EXPECT_GE(c.polls_sent, 10u);
    EXPECT_EQ(c.readings_taken, 0u) << "robot " << i;
    EXPECT_EQ(c.censored_taken, 0u) << "robot " << i;
    // Heard within the window (its states), so the silence was a late reply, not a weak link.
    EXPECT_GE(c.replies_lost, c.polls_sent - 1) << "robot " << i;
  }
}

TEST(CensoredReadings, APollGivesEachTeammateAReadingOrACensoredOneNeverBoth) {
  TeamOptions o;
  o.strategy = Strategy::kRand;
  o.minutes = 3.0;
  o.delay_min_s = 0.001;  // replies from prompt to well after the window, reordered
  o.delay_max_s = 4.0;
  o.loss = 0.3;
  Team team(o);
  team.run_seconds(180.0);
  for (int i = 0; i < 2; ++i) {
    const Node& n = team.node(i);
    const NodeCounters& c = n.counters();
    EXPECT_GE(c.polls_sent, 40u);
    EXPECT_GT(c.readings_taken, 0u);
    // One teammate: each closed poll is one of reading, censored, lost reply or unplaced.
    EXPECT_LE(c.readings_taken + c.censored_taken, c.polls_sent) << "robot " << i;
    EXPECT_EQ(keys(n.readings()).size() + keys(n.censored()).size(), n.readings().size() + n.censored().size());
    std::set<std::uint64_t> both = keys(n.readings());
    for (const std::uint64_t k : keys(n.censored())) EXPECT_TRUE(both.insert(k).second) << "an id in both arrays";
  }
}

TEST(CensoredReadings, ThePmLeadersMapGetsThem) {
  TeamOptions o;
  o.minutes = 20.0;
  Team team(o);
  // Wait for the first plan's drive, then the follower drops out just after a poll of the leader.
  for (int k = 0; k < 60 * 50 && team.node(1).mode() != Mode::kDriving; ++k) team.step();
  ASSERT_EQ(team.node(1).mode(), Mode::kDriving);
  ASSERT_TRUE(until_poll(team, 0, 10.0));
  team.set_out_of_range(1, true);
  team.run_seconds(30.0);
  EXPECT_GE(team.node(0).counters().censored_taken, 1u);
  const std::uint64_t plans = team.node(0).counters().plans;
  team.set_out_of_range(1, false);
  // Reconnected, the leader plans again: the refit's map holds the censored readings, apart.
  for (int k = 0; k < 180 * 50 && team.node(0).counters().plans == plans; ++k) team.step();
  ASSERT_GT(team.node(0).counters().plans, plans);
  team.run_seconds(5.0);
  ASSERT_NE(team.node(0).map(), nullptr);
  const estimation::ReadingStore& store = team.node(0).map()->store();
  EXPECT_GE(store.censored_size(), 1u);
  for (const estimation::Reading& r : store.censored()) EXPECT_TRUE(r.censored);
  for (const estimation::Reading& r : store.readings()) EXPECT_FALSE(r.censored);
  EXPECT_TRUE(team.node(0).map()->ready());
  // The follower's censored readings reached the leader too (relay), once.
  EXPECT_EQ(keys(team.node(0).censored()), keys(team.node(1).censored()));
}

}  // namespace
}  // namespace commap::firmware
