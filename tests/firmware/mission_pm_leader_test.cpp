// PmLeader's state machine on the mission bench: connect, plan, direct (resent, given up, acked),
// drive, replan when both have arrived, and step (6) with the search for a silent follower.
#include "firmware/mission/pm_leader.hpp"

#include <gtest/gtest.h>

#include "tests/firmware/mission_bench.hpp"

namespace commap::firmware {
namespace {

using testing::MissionBench;
using testing::says_now;
namespace heard = testing::heard;
using State = PmLeader::State;

// A plan job the worker found: targets 10 m away, backups near the start.
void found_plan(Job& j) {
  j.ok = true;
  j.plan.found = true;
  j.plan.leader_target = {10.0, 1.0};
  j.plan.follower_target = {10.0, 5.0};
  j.plan.leader_backup = {2.0, 1.0};
  j.plan.follower_backup = {2.0, 3.0};
  j.plan.leader_travel_m = j.plan.follower_travel_m = 9.0;
  j.path = MissionBench::path({1.0, 1.0}, {10.0, 1.0});
}

struct PmLeaderTest : ::testing::Test {
  MissionBench b;
  PmLeader m{b.services(0)};
  void SetUp() override { m.enter(b.clock.now()); }
  void tick(double s = 0.1) {
    b.advance_s(s);
    m.run(b.clock.now());
  }
  // From the start to kDirective with the follower in touch.
  void to_directive() {
    b.team.in_touch[1] = true;
    b.team.state(1, heard::kNothing, b.clock.now(), {1.0, 3.0});
    tick();
    ASSERT_EQ(m.state(), State::kPlanning);
    ASSERT_TRUE(b.finish_job(found_plan));
    tick();
    ASSERT_EQ(m.state(), State::kDirective);
  }
};

TEST_F(PmLeaderTest, WaitsForItsFollowerInTouchBothWays) {
  tick();
  EXPECT_EQ(m.state(), State::kConnect);
  b.team.in_touch[1] = true;
  b.team.hears_us = false;  // heard, but it does not hear us: a directive would not get through
  b.team.state(1, heard::kNothing, b.clock.now());
  tick();
  EXPECT_EQ(m.state(), State::kConnect);
  b.team.hears_us = true;
  tick();
  EXPECT_EQ(m.state(), State::kPlanning);
  EXPECT_EQ(b.jobs.job().kind, JobKind::kPlanPair);
  EXPECT_EQ(b.counters.jobs, 1u);
  EXPECT_TRUE(m.discarding());  // the seed discards the pair's readings while it plans
}

// Its last periodic reply can be two polls old (21 s with six robots): the leader probes and
// plans only once the follower has answered within 2.5 s, so the directive gets through.
TEST_F(PmLeaderTest, ProbesItsFollowerAndPlansOnlyOnceItAnswersNow) {
  b.team.in_touch[1] = true;
  b.team.answered_now = false;
  b.team.state(1, heard::kNothing, b.clock.now(), {1.0, 3.0});
  tick();
  EXPECT_EQ(m.state(), State::kConnect);
  EXPECT_EQ(b.team.probes, 1);
  tick();
  EXPECT_EQ(m.state(), State::kConnect);
  EXPECT_EQ(b.team.probes, 2);  // the node sends at most one a second (Node::Impl::probe)
  b.team.answered_now = true;
  tick();
  EXPECT_EQ(m.state(), State::kPlanning);
  EXPECT_EQ(b.team.probes, 2);
}

TEST_F(PmLeaderTest, APlanBecomesADirectiveAndTheAckSetsItOff) {
  to_directive();
  EXPECT_FALSE(m.discarding());
  EXPECT_EQ(b.counters.plans, 1u);
  ASSERT_EQ(b.team.count<wire::DirectiveMsg>(), 1);
  const wire::DirectiveMsg& d = b.team.last<wire::DirectiveMsg>();
  EXPECT_EQ(d.follower, 1);
  EXPECT_DOUBLE_EQ(d.target.x, 10.0);
  EXPECT_DOUBLE_EQ(d.backup.y, 3.0);
  EXPECT_FALSE(b.drive.active());  // the leader stands until the ack
  wire::AckMsg a;
  a.plan_id = d.plan_id;
  m.on_ack(2, a);  // not its follower's
  EXPECT_EQ(b.counters.directives_acked, 0u);
  m.on_ack(1, a);
  EXPECT_EQ(b.counters.directives_acked, 1u);
  tick();
  EXPECT_EQ(m.state(), State::kDriving);
  EXPECT_TRUE(b.drive.active());
}

TEST_F(PmLeaderTest, AnUnackedDirectiveIsResentThenGivenUpWhenTheFollowerFallsSilent) {
  to_directive();
  tick(1.0);
  EXPECT_EQ(b.team.count<wire::DirectiveMsg>(), 2);
  EXPECT_EQ(b.counters.directives_resent, 1u);
  // Each copy carries the whole travel time from its sending.
  const std::int64_t first_deadline = m.deadline();
  tick(1.0);
  EXPECT_GT(m.deadline(), first_deadline);
  for (int i = 0; i < 100 && m.state() == State::kDirective; ++i) tick(0.5);
  EXPECT_EQ(m.state(), State::kConnect);
  EXPECT_EQ(b.counters.directives_given_up, 1u);
  wire::AckMsg a;
  a.plan_id = m.directive().plan_id;
  m.on_ack(1, a);  // the ack came after all
  EXPECT_EQ(b.counters.acks_late, 1u);
  EXPECT_EQ(b.counters.directives_acked, 0u);
}

TEST_F(PmLeaderTest, BothArrivedAndInTouchReplans) {
  to_directive();
  wire::AckMsg a;
  a.plan_id = b.team.last<wire::DirectiveMsg>().plan_id;
  m.on_ack(1, a);
  tick();
  b.drive.clear();  // driven to the end
  tick();
  EXPECT_EQ(m.state(), State::kArrived);
  tick();
  EXPECT_EQ(m.state(), State::kArrived);  // the follower is still on its way
  b.team.state(1, heard::kArrived, b.clock.now());
  tick();
  EXPECT_EQ(m.state(), State::kConnect);
  EXPECT_EQ(b.counters.replans_connected, 1u);
}

// What its state message tells the follower at each step (the wire carries these facts, not its
// Mode): a directive coming from connect to directive, the pair's readings discarded while it
// plans, nothing while it drives, arrived at its target.
TEST_F(PmLeaderTest, SaysItsFactsInEachStep) {
  tick();
  ASSERT_EQ(m.state(), State::kConnect);
  EXPECT_EQ(says_now(m), heard::kLeaderConnecting);
  b.team.in_touch[1] = true;
  b.team.state(1, heard::kNothing, b.clock.now(), {1.0, 3.0});
  tick();
  ASSERT_EQ(m.state(), State::kPlanning);
  EXPECT_EQ(says_now(m), heard::kLeaderPlanning);
  ASSERT_TRUE(b.finish_job(found_plan));
  tick();
  ASSERT_EQ(m.state(), State::kDirective);
  EXPECT_EQ(says_now(m), heard::kLeaderDirecting);
  wire::AckMsg a;
  a.plan_id = b.team.last<wire::DirectiveMsg>().plan_id;
  m.on_ack(1, a);
  tick();
  ASSERT_EQ(m.state(), State::kDriving);
  EXPECT_EQ(says_now(m), heard::kNothing);
  b.drive.clear();  // driven to the end
  tick();
  ASSERT_EQ(m.state(), State::kArrived);
  EXPECT_EQ(says_now(m), heard::kArrived);
}

TEST_F(PmLeaderTest, AMissedDeadlineGoesToTheBackupAndThenLooksForTheFollower) {
  to_directive();
  wire::AckMsg a;
  a.plan_id = b.team.last<wire::DirectiveMsg>().plan_id;
  m.on_ack(1, a);
  tick();
  ASSERT_EQ(m.state(), State::kDriving);
  b.team.in_touch[1] = false;
  while (b.clock.now() <= m.deadline()) b.advance_s(1.0);
  tick();
  EXPECT_EQ(m.state(), State::kBackup);
  EXPECT_EQ(b.counters.deadlines_missed, 1u);
  EXPECT_EQ(b.counters.backups_taken, 1u);
  EXPECT_FALSE(b.drive.active());
  tick();  // asks for the path to its own backup
  ASSERT_EQ(b.jobs.job().kind, JobKind::kPath);
  EXPECT_DOUBLE_EQ(b.jobs.job().to.x, 2.0);
  EXPECT_DOUBLE_EQ(b.jobs.job().to.y, 1.0);
  ASSERT_TRUE(b.finish_job([](Job& j) {
    j.ok = true;
    j.path = MissionBench::path(j.from, j.to);
  }));
  tick();
  EXPECT_TRUE(b.drive.active());
  b.drive.clear();  // there
  // Standing there out of touch for 20 s: to the follower's backup.
  for (int i = 0; i < 25 && b.counters.partner_searches == 0; ++i) tick(1.0);
  EXPECT_EQ(b.counters.partner_searches, 1u);
  EXPECT_DOUBLE_EQ(b.jobs.job().to.y, 3.0);
  // Back in touch both ways: connect again.
  b.team.in_touch[1] = true;
  b.team.state(1, heard::kNothing, b.clock.now());
  tick();
  EXPECT_EQ(m.state(), State::kConnect);
  EXPECT_EQ(m.mode(), Mode::kConnect);
}

TEST_F(PmLeaderTest, NothingIsDiscardedOrAckedOnceTheMissionEnded) {
  b.team.in_touch[1] = true;
  b.team.state(1, heard::kNothing, b.clock.now());
  tick();
  ASSERT_TRUE(m.discarding());
  m.exit();  // the mission time is over while it plans
  EXPECT_TRUE(m.ended());
  EXPECT_FALSE(m.discarding());
  ASSERT_TRUE(b.finish_job(found_plan));
  m.run(b.clock.now());  // (the node runs no mission after the end; the plan would go out)
  wire::AckMsg a;
  a.plan_id = b.team.last<wire::DirectiveMsg>().plan_id;
  m.on_ack(1, a);
  EXPECT_EQ(b.counters.acks_late, 1u);
  EXPECT_EQ(b.counters.directives_acked, 0u);
}

TEST_F(PmLeaderTest, AFailedPlanRetriesAfterAPause) {
  b.team.in_touch[1] = true;
  b.team.state(1, heard::kNothing, b.clock.now());
  tick();
  ASSERT_TRUE(b.finish_job([](Job& j) { j.ok = false; }));
  tick();
  EXPECT_EQ(m.state(), State::kConnect);
  tick();
  EXPECT_EQ(m.state(), State::kConnect);  // the 2 s pause
  tick(2.0);
  EXPECT_EQ(m.state(), State::kPlanning);
  EXPECT_EQ(b.counters.plans, 0u);
}

}  // namespace
}  // namespace commap::firmware
