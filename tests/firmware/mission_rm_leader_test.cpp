// RmLeader's state machine on the mission bench: a region planned once its followers are in
// touch, a directive each (resent until acked), the drive to the centre, the wait for the
// followers at their safe places, the survey and the replan when all are back.
#include "firmware/mission/rm_leader.hpp"

#include <gtest/gtest.h>

#include "tests/firmware/mission_bench.hpp"

namespace commap::firmware {
namespace {

using testing::MissionBench;
using testing::says_now;
namespace heard = testing::heard;
using State = RmLeader::State;

void found_region(Job& j) {
  j.ok = true;
  planning::RmPlan& p = j.rm.plan;
  p.status = planning::RmStatus::kOk;
  p.centre = {10.0, 10.0};
  p.leader_travel_m = 12.0;
  for (std::size_t i = 0; i < j.rm.follower_ids.size(); ++i) {
    p.followers[i].safe = {8.0, 10.0 + static_cast<double>(i)};
    p.followers[i].backup = {9.0, 10.0};
    (void)p.followers[i].path.push_back({5.0, 15.0});
    p.followers[i].to_safe_m = 10.0;
    p.followers[i].path_m = 8.0;
  }
  j.path = MissionBench::path(j.leader, p.centre);
}

struct RmLeaderTest : ::testing::Test {
  MissionBench b{Strategy::kRm, 3};
  const int group[2] = {1, 2};
  RmLeader m{b.services(0), group, 2};
  void SetUp() override { m.enter(b.clock.now()); }
  void tick(double s = 0.1) {
    b.advance_s(s);
    m.run(b.clock.now());
  }
  void both_in(unsigned facts) {
    for (int f = 1; f <= 2; ++f) {
      b.team.in_touch[static_cast<std::size_t>(f)] = true;
      b.team.state(f, facts, b.clock.now(), {1.0, static_cast<double>(f)});
    }
  }
  void ack(int f) {
    wire::AckMsg a;
    a.plan_id = b.jobs.job().id;
    m.on_ack(f, a);
  }
};

TEST_F(RmLeaderTest, PlansOnceEveryFollowerIsInTouch) {
  b.team.in_touch[1] = true;
  b.team.state(1, heard::kNothing, b.clock.now());
  tick();
  EXPECT_EQ(m.state(), State::kConnect);
  both_in(heard::kNothing);
  tick();
  ASSERT_EQ(m.state(), State::kPlanning);
  EXPECT_TRUE(m.discarding());
  EXPECT_EQ(b.jobs.job().kind, JobKind::kPlanRegion);
  EXPECT_EQ(b.jobs.job().rm.follower_ids.size(), 2u);
  EXPECT_EQ(b.jobs.job().rm.waypoints, 2);
}

TEST_F(RmLeaderTest, ASilentFollowerIsPlannedWithoutAfterTheSilenceLimit) {
  b.team.in_touch[1] = true;
  for (int i = 0; i < 20 && m.state() == State::kConnect; ++i) {
    b.team.state(1, heard::kNothing, b.clock.now());
    tick(1.0);
  }
  EXPECT_EQ(m.state(), State::kPlanning);
  EXPECT_EQ(b.jobs.job().rm.follower_ids.size(), 1u);
}

TEST_F(RmLeaderTest, DirectsEachFollowerDrivesToTheCentreAndSurveys) {
  both_in(heard::kNothing);
  tick();
  ASSERT_TRUE(b.finish_job(found_region));
  tick();
  ASSERT_EQ(m.state(), State::kDirective);
  EXPECT_EQ(b.counters.plans, 1u);
  EXPECT_EQ(b.team.count<wire::RmDirectiveMsg>(), 2);
  wire::StateMsg s;
  m.fill_state(s);  // the centre goes out in the state broadcast
  ASSERT_EQ(s.teammate_path.count, 1);
  EXPECT_DOUBLE_EQ(s.teammate_path.points[0].x, 10.0);
  ack(1);
  tick(1.0);  // the unacked one is resent
  EXPECT_EQ(b.team.count<wire::RmDirectiveMsg>(), 3);
  EXPECT_EQ(b.team.last<wire::RmDirectiveMsg>().follower, 2);
  EXPECT_EQ(b.counters.directives_resent, 1u);
  ack(2);
  tick();
  ASSERT_EQ(m.state(), State::kDriving);
  EXPECT_EQ(b.counters.directives_acked, 2u);
  b.arrive();
  tick();
  ASSERT_EQ(m.state(), State::kAtCentre);
  EXPECT_EQ(m.mode(), Mode::kArrived);
  tick();
  EXPECT_EQ(m.state(), State::kAtCentre);  // the followers are not at their safe places yet
  both_in(heard::kAtSafePlace);
  tick();
  ASSERT_EQ(m.state(), State::kSurvey);
  both_in(heard::kArrived);
  tick();
  EXPECT_EQ(m.state(), State::kConnect);
  EXPECT_EQ(b.counters.replans_connected, 1u);
}

// What its state message tells its followers at each step: as a PM leader's up to the drive
// (a directive coming, readings discarded while it plans), at the centre arrived, then surveying;
// its centre rides along as the teammate path.
TEST_F(RmLeaderTest, SaysItsFactsInEachStep) {
  tick();
  ASSERT_EQ(m.state(), State::kConnect);
  EXPECT_EQ(says_now(m), heard::kLeaderConnecting);
  both_in(heard::kNothing);
  tick();
  ASSERT_EQ(m.state(), State::kPlanning);
  EXPECT_EQ(says_now(m), heard::kLeaderPlanning);
  ASSERT_TRUE(b.finish_job(found_region));
  tick();
  ASSERT_EQ(m.state(), State::kDirective);
  EXPECT_EQ(says_now(m), heard::kLeaderDirecting);
  ack(1);
  ack(2);
  tick();
  ASSERT_EQ(m.state(), State::kDriving);
  EXPECT_EQ(says_now(m), heard::kNothing);
  b.arrive();
  tick();
  ASSERT_EQ(m.state(), State::kAtCentre);
  EXPECT_EQ(says_now(m), heard::kArrived);
  both_in(heard::kAtSafePlace);
  tick();
  ASSERT_EQ(m.state(), State::kSurvey);
  EXPECT_EQ(says_now(m), heard::kLeaderSurveying);
  wire::StateMsg s;
  m.fill_state(s);
  EXPECT_EQ(s.teammate_path.count, 1);
}

TEST_F(RmLeaderTest, NoAckInTheGiveUpTimeGivesTheRoundUp) {
  both_in(heard::kNothing);
  tick();
  ASSERT_TRUE(b.finish_job(found_region));
  tick();
  for (int i = 0; i < 15 && m.state() == State::kDirective; ++i) tick(1.0);
  EXPECT_EQ(m.state(), State::kConnect);
  EXPECT_EQ(b.counters.directives_given_up, 2u);
  ack(1);
  EXPECT_EQ(b.counters.acks_late, 1u);
}

}  // namespace
}  // namespace commap::firmware
