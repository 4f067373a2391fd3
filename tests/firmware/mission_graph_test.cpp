// GraphMission's state machine on the mission bench: to each step's place, the wait for every
// teammate at the same step, one poll, the dwell, the next step; the step in the state message.
#include "firmware/mission/graph_mission.hpp"

#include <gtest/gtest.h>

#include "tests/firmware/mission_bench.hpp"

namespace commap::firmware {
namespace {

using testing::MissionBench;
using testing::says_now;
namespace heard = testing::heard;
using State = GraphMission::State;

struct GraphMissionTest : ::testing::Test {
  MissionBench b{Strategy::kGraph, 2};
  GraphMission* m = nullptr;
  std::optional<GraphMission> storage;
  void SetUp() override {
    (void)b.config.graph_route.push_back({5.0, 1.0});
    (void)b.config.graph_route.push_back({5.0, 5.0});
    storage.emplace(b.services(0));
    m = &*storage;
    m->enter(b.clock.now());
  }
  void tick(double s = 0.1) {
    b.advance_s(s);
    m->run(b.clock.now());
  }
  void teammate_at(std::uint16_t step, unsigned facts) {
    b.team.state(1, facts, b.clock.now());
    b.team.peers[1].state.step = step;
  }
};

TEST_F(GraphMissionTest, WaitsForTheTeamAtEachStepPollsOnceAndGoesOn) {
  tick();
  ASSERT_EQ(b.jobs.job().kind, JobKind::kPath);
  EXPECT_DOUBLE_EQ(b.jobs.job().to.x, 5.0);
  ASSERT_TRUE(b.finish_job([](Job& j) {
    j.ok = true;
    j.path = MissionBench::path(j.from, j.to);
  }));
  tick();
  b.arrive();
  tick();
  ASSERT_EQ(m->state(), State::kAtStep);
  teammate_at(0, heard::kNothing);
  tick();
  EXPECT_EQ(b.team.polls, 0);  // the teammate is not there yet
  teammate_at(0, heard::kArrived);
  tick();
  EXPECT_EQ(b.team.polls, 1);
  tick(1.0);
  EXPECT_EQ(b.team.polls, 1);  // once per step
  tick(2.5);
  EXPECT_EQ(m->state(), State::kDriving);
  EXPECT_EQ(m->step(), 1);
  EXPECT_EQ(b.counters.configurations, 1u);
  EXPECT_EQ(b.counters.plans, 0u);
  wire::StateMsg s;
  m->fill_state(s);
  EXPECT_EQ(s.step, 1);
  EXPECT_EQ(s.teammate, wire::kToAll);  // the step has a field of its own
}

// What its state message tells its teammates: nothing on the way, arrived (and waiting) at the
// step's place and past the route's end, with its step.
TEST_F(GraphMissionTest, SaysItsFactsAndItsStep) {
  ASSERT_EQ(m->state(), State::kDriving);
  EXPECT_EQ(says_now(*m), heard::kNothing);
  b.pose = {5.0, 1.0, 0.0};  // already at the first step's place
  tick();
  ASSERT_EQ(m->state(), State::kAtStep);
  EXPECT_EQ(says_now(*m), heard::kArrived);
  wire::StateMsg s;
  m->fill_state(s);
  EXPECT_EQ(s.step, 0);
}

TEST_F(GraphMissionTest, ATeammateThatNeverComesIsNotWaitedForPastTheLimit) {
  b.pose = {5.0, 1.0, 0.0};  // already at the first step's place
  tick();
  ASSERT_EQ(m->state(), State::kAtStep);
  tick(60.0);
  EXPECT_EQ(b.team.polls, 0);
  tick(31.0);
  EXPECT_EQ(b.team.polls, 1);
}

// A step whose place cannot be reached is measured from where the robot stands, as any other:
// it waits there for the team (up to the limit, counted from its arrival there), polls once and
// dwells. The flags of the step before (its poll done, its arrival time) must not carry over:
// they made it leave at once, unmeasured.
TEST_F(GraphMissionTest, AnUnreachableStepIsMeasuredFromWhereItStands) {
  b.pose = {5.0, 1.0, 0.0};  // at the first step's place
  tick();
  ASSERT_EQ(m->state(), State::kAtStep);
  teammate_at(0, heard::kArrived);
  tick();
  ASSERT_EQ(b.team.polls, 1);
  tick(3.5);  // the dwell
  ASSERT_EQ(m->state(), State::kDriving);
  ASSERT_EQ(m->step(), 1);
  tick();  // asks for the path to the second step
  ASSERT_EQ(b.jobs.job().kind, JobKind::kPath);
  ASSERT_DOUBLE_EQ(b.jobs.job().to.y, 5.0);
  tick(60.0);  // the path takes long: the first step's arrival is 64 s old
  ASSERT_TRUE(b.finish_job([](Job& j) { j.ok = false; }));
  tick();
  ASSERT_EQ(m->state(), State::kAtStep);
  EXPECT_EQ(m->step(), 1);
  // The teammate is still at the first step: it waits, past where the old arrival would end it.
  tick(60.0);
  EXPECT_EQ(m->state(), State::kAtStep);
  EXPECT_EQ(m->step(), 1);
  EXPECT_EQ(b.team.polls, 1);
  teammate_at(1, heard::kArrived);
  tick();
  EXPECT_EQ(b.team.polls, 2);  // the step is measured
  EXPECT_EQ(m->step(), 1);
  tick(3.5);
  EXPECT_EQ(m->step(), 2);
  EXPECT_EQ(b.counters.configurations, 2u);
}

TEST_F(GraphMissionTest, StaysWhenTheRouteIsDone) {
  b.config.graph_route.clear();
  tick();
  EXPECT_EQ(m->state(), State::kDone);
  EXPECT_EQ(m->mode(), Mode::kArrived);
  EXPECT_EQ(says_now(*m), heard::kArrived);
}

}  // namespace
}  // namespace commap::firmware
