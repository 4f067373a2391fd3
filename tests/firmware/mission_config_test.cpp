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

TEST(MissionConfig, AcceptsASoundPair) { EXPECT_FALSE(check(pm_pair()).has_value()); }

TEST(MissionConfig, RefusesWhatCannotRun) {
  auto expect_error = [](MissionConfig c, const char* fragment) {
    const auto e = check(c);
    ASSERT_TRUE(e.has_value()) << fragment;
    EXPECT_NE(e->message.find(fragment), std::string::npos) << e->message;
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
}

}  // namespace
}  // namespace commap::firmware
