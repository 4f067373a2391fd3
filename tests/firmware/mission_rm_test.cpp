// Region Mapping missions of Nodes over the simulated board (tests/firmware/team_harness.hpp):
// steps (1) to (5) of seed 000 III B end to end, the followers waiting at their safe places until
// the leader stands at the centre, the leader waiting for every follower before the survey and
// after it, the backup of a follower that cannot reach its leader at its last waypoint, the
// regrouping with a silent leader, two groups, and no allocation after initialisation.
#include <gtest/gtest.h>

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

bool wait_for(Team& team, int i, Mode m, double max_s) {
  for (int k = 0; k < static_cast<int>(max_s * 50); ++k) {
    if (team.node(i).mode() == m) return true;
    team.step();
  }
  return team.node(i).mode() == m;
}

TeamOptions rm_options(int robots, double minutes) {
  TeamOptions o;
  o.strategy = Strategy::kRm;
  o.robots = robots;
  o.minutes = minutes;
  return o;
}

TEST(RmMission, LeaderAndTwoFollowersPlanWaitSurveyAndReplan) {
  // 12 minutes: the second survey starts at 505 s (436 s before the map's variance held beta's
  // uncertainty, which sends the first region's followers farther).
  Team team(rm_options(3, 12.0));
  ASSERT_EQ(team.node(0).role(), Role::kLeader);
  ASSERT_EQ(team.node(1).role(), Role::kFollower);
  int surveys = 0, returns = 0, follower_surveys = 0;
  Mode last = team.node(0).mode();
  Pose2 survey_start{};
  double leader_moved_in_survey = 0.0;
  for (int k = 0; k < (12 * 60 + 10) * 50; ++k) {
    team.step();
    const Mode now = team.node(0).mode();
    for (int f = 1; f < 3; ++f) {
      // Followers never start their waypoints before the leader stands at the centre (4).
      if (team.node(f).mode() == Mode::kSurvey) {
        EXPECT_EQ(now, Mode::kSurvey) << "follower " << f << " surveys while the leader is " << to_string(now);
        ++follower_surveys;
      }
    }
    if (now != last && now == Mode::kSurvey) {
      // The leader starts the survey only with every follower waiting at its safe place.
      ++surveys;
      for (int f = 1; f < 3; ++f) EXPECT_EQ(team.node(f).mode(), Mode::kSafe) << "follower " << f;
      survey_start = team.true_pose(0);
    }
    if (now == Mode::kSurvey) {
      const Pose2 p = team.true_pose(0);
      leader_moved_in_survey = std::max(leader_moved_in_survey, std::hypot(p.x - survey_start.x, p.y - survey_start.y));
    }
    if (last == Mode::kSurvey && now == Mode::kConnect) {
      // (5): replanning only once every follower is back in touch at the end of its path.
      ++returns;
      for (int f = 1; f < 3; ++f) EXPECT_EQ(team.node(f).mode(), Mode::kArrived) << "follower " << f;
    }
    last = now;
  }
  const NodeCounters& c = team.node(0).counters();
  EXPECT_GE(surveys, 2);
  EXPECT_GE(returns, 1);
  EXPECT_GT(follower_surveys, 0);
  EXPECT_LT(leader_moved_in_survey, 0.1);  // the leader stands still at the centre
  EXPECT_GE(c.plans, 2u);
  EXPECT_GE(c.replans_connected, 1u);
  EXPECT_GE(c.directives_acked, 4u);  // two followers, two plans
  EXPECT_EQ(team.node(0).mode(), Mode::kFinished);
  ASSERT_NE(team.node(0).map(), nullptr);
  EXPECT_EQ(team.node(1).map(), nullptr);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(team.node(i).counters().readings_taken, 30u) << "robot " << i;
    EXPECT_EQ(keys(team.node(i)), keys(team.node(0))) << "robot " << i;
  }
  // The followers walked their regions: farther than the leader, which stands during surveys.
  EXPECT_GT(team.node(1).distance_m() + team.node(2).distance_m(), 2.0 * 20.0);
}

TEST(RmMission, LeaderAtTheCentreWaitsForEveryFollower) {
  Team team(rm_options(3, 20.0));
  ASSERT_TRUE(wait_for(team, 0, Mode::kDriving, 120));
  // No one hears anyone from the moment the leader drives to the centre: there it must not start
  // the survey, and the followers must not start their waypoints (they wait at their safe
  // places), for as long as the silence is short.
  team.set_blackout(true);
  ASSERT_TRUE(wait_for(team, 0, Mode::kArrived, 300));
  team.run_seconds(10.0);
  EXPECT_EQ(team.node(0).mode(), Mode::kArrived);
  for (int f = 1; f < 3; ++f) EXPECT_NE(team.node(f).mode(), Mode::kSurvey) << "follower " << f;
  team.set_blackout(false);
  ASSERT_TRUE(wait_for(team, 0, Mode::kSurvey, 300));
  ASSERT_TRUE(wait_for(team, 1, Mode::kSurvey, 10));
}

TEST(RmMission, FollowerOutOfTouchAtItsLastWaypointTakesItsBackup) {
  Team team(rm_options(2, 20.0));
  ASSERT_TRUE(wait_for(team, 1, Mode::kSurvey, 400));
  team.set_blackout(true);
  ASSERT_TRUE(wait_for(team, 1, Mode::kBackup, 600));
  EXPECT_GE(team.node(1).counters().backups_taken, 1u);
  EXPECT_EQ(team.node(0).mode(), Mode::kSurvey);  // the leader keeps waiting at the centre
  const std::uint64_t plans = team.node(0).counters().plans;
  team.set_blackout(false);
  ASSERT_TRUE(wait_for(team, 1, Mode::kArrived, 60));
  ASSERT_TRUE(wait_for(team, 0, Mode::kPlanning, 60));
  ASSERT_TRUE(wait_for(team, 1, Mode::kDriving, 60));
  EXPECT_GT(team.node(0).counters().plans, plans);
}

TEST(RmMission, FollowerWaitingForASilentLeaderDrivesToWhereItLastHeardIt) {
  // The leader stops for good while its follower waits at its safe place: once the leader should
  // have been at the centre and has been silent for twice the silence timeout, the follower
  // regroups at the leader's last known position instead of waiting forever.
  Team team(rm_options(2, 20.0));
  ASSERT_TRUE(wait_for(team, 1, Mode::kDriving, 120));
  team.kill(0);
  const Pose2 leader = team.true_pose(0);
  ASSERT_TRUE(wait_for(team, 1, Mode::kBackup, 900));
  EXPECT_GE(team.node(1).counters().leader_silences, 1u);
  team.run_seconds(300.0);
  const Pose2 f = team.true_pose(1);
  EXPECT_LT(std::hypot(f.x - leader.x, f.y - leader.y), 1.0);
}

TEST(RmMission, TwoGroupsOfTwoNeverAllocateAfterInitialisation) {
  TeamOptions o = rm_options(4, 3.0);
  o.group = 2;
  Team team(o);
  ASSERT_EQ(team.node(2).role(), Role::kLeader);
  ASSERT_EQ(team.node(3).role(), Role::kFollower);
  team.step();
  std::uint64_t violations = 0;
  {
    test::HeapTripwire wire;
    team.run_seconds(3.0 * 60 + 5);
    violations = wire.violations();
  }
  EXPECT_EQ(violations, 0u);
  EXPECT_GE(team.node(0).counters().plans, 1u);
  EXPECT_GE(team.node(2).counters().plans, 1u);
  for (int i = 1; i < 4; ++i) EXPECT_EQ(keys(team.node(i)), keys(team.node(0))) << "robot " << i;
}

}  // namespace
}  // namespace commap::firmware
