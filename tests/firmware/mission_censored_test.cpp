// Censored readings in whole missions over the simulated board (tests/firmware/team_harness.hpp):
// a teammate that goes out of range is silent to a poll, and while its last state is recent
// that silence is a censored reading (placed at its last position, at the link cutoff), relayed
// to every teammate once, fed to the leader's map; stale or unknown positions give none, and a
// reply that comes late is neither a reading nor a censored one.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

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
    const hal::Nanos gone_at = team.clock().now();  // robot 0's last state of robot 2 is at most this late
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

    // Away for 40 s: its last state grows stale (3 s); a RAND robot always drives, so its last
    // state's path places it (walked at cruise speed) for 20 s more and then nothing does: the
    // polls at about +10 and +20 s may take a censored reading of it, on its path near where it
    // truly was, the later ones none. Robot 1, still in range, gets robot 0's censored reading
    // by relay; robot 2 cannot.
    const std::uint64_t taken = n0.counters().censored_taken;
    const std::uint64_t unplaced = n0.counters().censored_unplaced;
    const std::uint64_t placed = n0.censored_placements();
    const std::uint64_t key = estimation::reading_key(c.robot, c.seq);
    const hal::Nanos out_at = team.clock().now();
    std::array<hal::Nanos, 4> polled{};
    std::array<Pose2, 4> truth{};
    for (std::size_t k = 0; k < polled.size(); ++k) {
      test::HeapTripwire wire;
      ASSERT_TRUE(until_poll(team, 0, 12.0));
      polled[k] = team.clock().now();
      truth[k] = team.true_pose(2);
      violations += wire.violations();
    }
    // The rest of the 40 s, and at least the last poll's window.
    run_without_heap(team, std::max(2.5, 40.0 - static_cast<double>(team.clock().now() - out_at) / 1e9), violations);
    int late = 0;  // polls more than 20 s (the path's bound) after robot 2's last state
    for (const hal::Nanos t : polled) late += t - gone_at > 21 * hal::kNanosPerSecond ? 1 : 0;
    ASSERT_GE(late, 1);
    EXPECT_GE(n0.counters().censored_unplaced, unplaced + static_cast<std::uint64_t>(late));
    EXPECT_EQ(n0.counters().censored_taken - taken, n0.censored_placements() - placed);
    EXPECT_LE(n0.counters().censored_taken - taken, polled.size() - static_cast<std::size_t>(late));
    for (std::uint64_t k = placed; k < n0.censored_placements(); ++k) {
      const CensoredPlacement& pl = n0.censored_placement(k);
      EXPECT_EQ(pl.peer, 2);
      EXPECT_EQ(pl.how, CensoredPlace::kPath);
      EXPECT_LE(pl.poll_at - gone_at, 20 * hal::kNanosPerSecond) << "a censored reading placed at a stale position";
      std::size_t j = 0;
      while (j + 1 < polled.size() && polled[j] < pl.poll_at) ++j;
      EXPECT_LT(dist(pl.src, truth[j]), 2.0) << "placed off robot 2's true position, poll " << j;
    }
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

// How honest the placements are: a PM team of four whose robots drop out of range in turn (and
// whatever silences the map gives on its own), every censored reading's source compared with the
// silent teammate's true position at the poll. A state under 3 s old is the direct rule; the
// rest are placed by the last state's prediction (standing still, or along its path).
TEST(CensoredReadings, PredictedPlacesAreNearTheTeammatesTruePositions) {
  TeamOptions o;
  o.robots = 4;
  o.minutes = 12.0;
  Team team(o);
  const int n = team.size();
  std::vector<hal::Nanos> times;
  std::vector<std::array<Pose2, 4>> poses;
  std::vector<std::uint64_t> seen(static_cast<std::size_t>(n), 0);
  std::array<std::vector<double>, 3> errors;  // by CensoredPlace
  std::uint64_t violations = 0;
  const int steps = static_cast<int>(o.minutes * 60.0 * 50.0) - 100;
  for (int k = 0; k < steps; ++k) {
    // From 60 s on, robot (k / 60 s) % 4 is out of everyone's range for 25 s of every 60 s.
    const int second = k / 50;
    for (int i = 0; i < n; ++i) team.set_out_of_range(i, second >= 60 && (second / 60) % n == i && second % 60 < 25);
    {
      test::HeapTripwire wire;
      team.step();
      violations += wire.violations();
    }
    times.push_back(team.clock().now());
    std::array<Pose2, 4> now{};
    for (int i = 0; i < n; ++i) now[static_cast<std::size_t>(i)] = team.true_pose(i);
    poses.push_back(now);
    for (int i = 0; i < n; ++i) {
      const Node& node = team.node(i);
      std::uint64_t& s = seen[static_cast<std::size_t>(i)];
      ASSERT_LE(node.censored_placements() - s, Node::kCensoredPlacementsKept);
      for (; s < node.censored_placements(); ++s) {
        const CensoredPlacement& pl = node.censored_placement(s);
        // The poll went out in the step that ended at or just after pl.poll_at.
        const auto it = std::lower_bound(times.begin(), times.end(), pl.poll_at);
        ASSERT_NE(it, times.end());
        const Pose2 truth = poses[static_cast<std::size_t>(it - times.begin())][static_cast<std::size_t>(pl.peer)];
        errors[static_cast<std::size_t>(pl.how)].push_back(dist(pl.src, truth));
      }
    }
  }
  EXPECT_EQ(violations, 0u);
  std::uint64_t taken = 0, still = 0, on_path = 0;
  for (int i = 0; i < n; ++i) {
    const NodeCounters& c = team.node(i).counters();
    taken += c.censored_taken;
    still += c.censored_still;
    on_path += c.censored_on_path;
  }
  EXPECT_EQ(still, errors[static_cast<std::size_t>(CensoredPlace::kStill)].size());
  EXPECT_EQ(on_path, errors[static_cast<std::size_t>(CensoredPlace::kPath)].size());
  EXPECT_EQ(taken, errors[0].size() + still + on_path);
  const auto quantiles = [](std::vector<double> e, const char* what) {
    std::sort(e.begin(), e.end());
    const auto q = [&](double f) { return e.empty() ? 0.0 : e[std::min(e.size() - 1, static_cast<std::size_t>(f * static_cast<double>(e.size())))]; };
    std::printf("censored placement error, %s: %zu readings, median %.2f m, p95 %.2f m, max %.2f m\n", what, e.size(),
                q(0.5), q(0.95), e.empty() ? 0.0 : e.back());
    return q(0.95);
  };
  std::vector<double> predicted = errors[1], all = errors[0];
  predicted.insert(predicted.end(), errors[2].begin(), errors[2].end());
  all.insert(all.end(), predicted.begin(), predicted.end());
  std::printf("censored readings: %zu with the prediction, %zu of them by the 3 s rule alone\n", all.size(), errors[0].size());
  const double p95_direct = quantiles(errors[0], "3 s rule");
  const double p95_still = quantiles(errors[1], "standing still");
  const double p95_path = quantiles(errors[2], "along the path");
  const double p95_predicted = quantiles(predicted, "predicted (still + path)");
  const double p95_all = quantiles(all, "all");
  (void)p95_direct;
  (void)p95_still;
  (void)p95_path;
  // The prediction adds readings, and places them about as well as the 3 s rule (1.4 m at
  // cruise speed): 2 m is below the map's lengthscales and the signal's shadowing correlation.
  EXPECT_GT(predicted.size(), errors[0].size() / 2);
  EXPECT_LT(p95_predicted, 2.0);
  EXPECT_LT(p95_all, 2.0);
}

}  // namespace
}  // namespace commap::firmware
