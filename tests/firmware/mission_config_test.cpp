// The mission config's self-check and the seed's parameter tables.
#include "firmware/mission/config.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace commap::firmware {
namespace {

MissionConfig pm_pair() {
  MissionConfig c;
  c.self = 0;
  c.strategy = Strategy::kPm;
  (void)c.team.members.push_back({0, {2, 0, 0, 0, 0, 0}, Role::kLeader, 1});
  (void)c.team.members.push_back({1, {2, 0, 0, 0, 0, 1}, Role::kFollower, 0});
  return c;
}

TEST(MissionConfig, SeedTables) {
  EXPECT_EQ(seed_poll_period_s(2, Strategy::kPm), 3.0);
  EXPECT_EQ(seed_poll_period_s(2, Strategy::kRand), 3.5);
  EXPECT_EQ(seed_poll_period_s(4, Strategy::kPm), 5.0);
  EXPECT_EQ(seed_poll_period_s(4, Strategy::kRand), 10.0);
  EXPECT_EQ(seed_poll_period_s(6, Strategy::kPm), 10.0);
  EXPECT_EQ(seed_poll_period_s(6, Strategy::kRand), 18.0);
  EXPECT_EQ(seed_d_min_m(2), 25.0);
  EXPECT_EQ(seed_d_min_m(4), 20.0);
  EXPECT_EQ(seed_d_min_m(6), 15.0);
}

TEST(MissionConfig, AcceptsASoundPair) { EXPECT_TRUE(check(pm_pair()).ok()); }

TEST(MissionConfig, RefusesWhatCannotRun) {
  auto expect_error = [](MissionConfig c, const char* fragment) {
    const Status e = check(c);
    ASSERT_FALSE(e.ok()) << fragment;
    EXPECT_NE(e.error().message.find(fragment), std::string::npos) << e.error().message;
  };
  MissionConfig c = pm_pair();
  c.self = 7;
  expect_error(c, "not in the team");
  c = pm_pair();
  c.team.members[1].id = 0;
  expect_error(c, "twice");
  c = pm_pair();
  c.team.members[1].mac = c.team.members[0].mac;
  expect_error(c, "same MAC");
  c = pm_pair();
  c.team.members[1].role = Role::kLeader;
  expect_error(c, "leader and a follower");
  c = pm_pair();
  c.team.members[0].partner = 5;
  expect_error(c, "not in the team");
  c = pm_pair();
  c.strategy = Strategy::kRand;
  expect_error(c, "solo");
  c = pm_pair();
  c.limits.cruise_m_s = std::nan("");
  expect_error(c, "cruise");
  c = pm_pair();
  c.limits.minutes = -1;
  expect_error(c, "minutes");
  c = pm_pair();
  c.limits.candidates = 0;
  expect_error(c, "candidates");
  c = pm_pair();
  c.start.x = INFINITY;
  expect_error(c, "start");
  c = pm_pair();
  c.limits.link_cutoff_dbm = -130;
  expect_error(c, "link cutoff");
  c = pm_pair();
  c.limits.link_cutoff_dbm = std::nan("");
  expect_error(c, "link cutoff");
  EXPECT_EQ(MissionLimits{}.link_cutoff_dbm, -93.0);  // the seed's cutoff
}

// RM: one leader (0) with followers 1..n-1, or two leaders when `second` names one.
MissionConfig rm_group(int n, int second = -1) {
  MissionConfig c;
  c.self = 0;
  c.strategy = Strategy::kRm;
  for (int i = 0; i < n; ++i) {
    const bool leads = i == 0 || i == second;
    const int leader = second > 0 && i >= second ? second : 0;
    (void)c.team.members.push_back(
        {i, {2, 0, 0, 0, 0, static_cast<std::uint8_t>(i)}, leads ? Role::kLeader : Role::kFollower, leads ? -1 : leader});
  }
  return c;
}

TEST(MissionConfig, RmSeedTablesAndSoundGroups) {
  EXPECT_EQ(seed_poll_period_s(4, Strategy::kRm), 5.0);  // the seed gives RM the periods of PM
  EXPECT_EQ(seed_rm_waypoints(2, 1), 3);                 // n_w = 3 |R_f| with 2 robots
  EXPECT_EQ(seed_rm_waypoints(4, 1), 2);                 // 2 |R_f| with 4 (RM-2)
  EXPECT_EQ(seed_rm_waypoints(6, 2), 2);                 // |R_f| with 6 (RM-3)
  EXPECT_EQ(seed_rm_waypoints(2, 5), 12);                // at most the assignment's 12
  EXPECT_STREQ(to_string(Strategy::kRm), "rm");
  EXPECT_TRUE(check(rm_group(2)).ok());
  EXPECT_TRUE(check(rm_group(6)).ok());     // RM-6: a leader and 5 followers
  EXPECT_TRUE(check(rm_group(6, 3)).ok());  // RM-3, two groups
}

TEST(MissionConfig, RefusesRmTeamsThatCannotRun) {
  auto expect_error = [](MissionConfig c, const char* fragment) {
    const Status e = check(c);
    ASSERT_FALSE(e.ok()) << fragment;
    EXPECT_NE(e.error().message.find(fragment), std::string::npos) << e.error().message;
  };
  expect_error(rm_group(7), "1 to 5 followers");  // six followers
  MissionConfig c = rm_group(1);
  expect_error(c, "1 to 5 followers");  // a leader alone
  c = rm_group(6, 2);  // leaders 0 and 2, then 4 leads 5
  c.team.members[4].role = Role::kLeader;
  c.team.members[4].partner = -1;
  c.team.members[5].partner = 4;
  expect_error(c, "at most 2 leaders");
  c = rm_group(3);
  c.team.members[2].partner = 1;  // a follower
  expect_error(c, "is not a leader");
  c = rm_group(3);
  c.team.members[2].role = Role::kSolo;
  expect_error(c, "leaders or followers");
  c = rm_group(3);
  c.limits.rm_waypoints = 13;
  expect_error(c, "RM waypoints");
  c = rm_group(3);
  c.limits.rm_regions = 0;
  expect_error(c, "RM regions");
}

}  // namespace
}  // namespace commap::firmware
