// RmFollower's state machine on the mission bench: its directive acked, each leg asked for and
// driven (safe destination, waypoints, backup), the wait for the leader's survey, the backup
// when the leader is out of touch at the last waypoint.
#include "firmware/mission/rm_follower.hpp"

#include <gtest/gtest.h>

#include "tests/firmware/mission_bench.hpp"

namespace commap::firmware {
namespace {

using testing::MissionBench;
using testing::says_now;
namespace heard = testing::heard;
using State = RmFollower::State;

struct RmFollowerTest : ::testing::Test {
  MissionBench b{Strategy::kRm, 2};
  RmFollower m{b.services(1)};
  void SetUp() override { m.enter(b.clock.now()); }
  void tick(double s = 0.1) {
    b.advance_s(s);
    m.run(b.clock.now());
  }
  // The leg asked for now: found, driven to its end.
  void drive_leg() {
    ASSERT_EQ(b.jobs.job().kind, JobKind::kPath);
    ASSERT_TRUE(b.finish_job([](Job& j) {
      j.ok = true;
      j.path = MissionBench::path(j.from, j.to);
    }));
    tick();
    ASSERT_TRUE(b.drive.active());
    b.arrive();
  }
  static wire::RmDirectiveMsg directive() {
    wire::RmDirectiveMsg d;
    d.plan_id = 3;
    d.follower = 1;
    d.centre = {10.0, 10.0};
    d.safe = {5.0, 5.0};
    d.backup = {6.0, 6.0};
    d.deadline_ms = 60000;
    d.waypoints.count = 2;
    d.waypoints.points[0] = {5.0, 12.0};
    d.waypoints.points[1] = {3.0, 12.0};
    return d;
  }
};

TEST_F(RmFollowerTest, SafePlaceThenTheWaypointsOnceTheLeaderSurveys) {
  b.team.in_touch[0] = true;
  b.team.state(0, heard::kLeaderDirecting, b.clock.now());
  tick();
  EXPECT_EQ(m.state(), State::kWaiting);
  m.on_rm_directive(directive(), b.clock.now());
  m.on_rm_directive(directive(), b.clock.now());  // a resend: acked again, nothing else
  EXPECT_EQ(b.team.count<wire::AckMsg>(), 2);
  EXPECT_EQ(m.state(), State::kToSafe);
  tick();
  drive_leg();
  tick();
  ASSERT_EQ(m.state(), State::kSafe);
  b.team.state(0, heard::kArrived, b.clock.now());
  tick();
  EXPECT_EQ(m.state(), State::kSafe);  // the leader is at the centre, not surveying yet
  b.team.state(0, heard::kLeaderSurveying, b.clock.now());
  tick();
  ASSERT_EQ(m.state(), State::kSurvey);
  tick();
  EXPECT_DOUBLE_EQ(b.jobs.job().to.y, 12.0);
  EXPECT_DOUBLE_EQ(b.jobs.job().to.x, 5.0);
  drive_leg();
  tick();
  tick();
  EXPECT_DOUBLE_EQ(b.jobs.job().to.x, 3.0);
  drive_leg();
  tick();
  EXPECT_EQ(m.state(), State::kDone);
  EXPECT_EQ(m.mode(), Mode::kArrived);
}

TEST_F(RmFollowerTest, OutOfTouchAtTheLastWaypointGoesToTheBackup) {
  m.on_rm_directive(directive(), b.clock.now());
  tick();
  drive_leg();
  tick();
  b.team.in_touch[0] = true;
  b.team.state(0, heard::kLeaderSurveying, b.clock.now());
  tick();
  for (int leg = 0; leg < 2; ++leg) {
    tick();
    drive_leg();
    tick();
  }
  ASSERT_EQ(m.state(), State::kDone);
  b.team.in_touch[0] = false;
  tick(6.0);
  ASSERT_EQ(m.state(), State::kBackup);
  EXPECT_EQ(b.counters.backups_taken, 1u);
  tick();
  EXPECT_DOUBLE_EQ(b.jobs.job().to.x, 6.0);
  b.team.in_touch[0] = true;
  tick();
  EXPECT_EQ(m.state(), State::kDone);
}

// What its state message tells its leader: at its safe place, then arrived at its last
// waypoint (waiting at both); nothing while it drives to them or to its backup.
TEST_F(RmFollowerTest, SaysItsFactsInEachStep) {
  b.team.in_touch[0] = true;
  tick();
  ASSERT_EQ(m.state(), State::kWaiting);
  EXPECT_EQ(says_now(m), heard::kNothing);
  m.on_rm_directive(directive(), b.clock.now());
  tick();
  ASSERT_EQ(m.state(), State::kToSafe);
  EXPECT_EQ(says_now(m), heard::kNothing);
  drive_leg();
  tick();
  ASSERT_EQ(m.state(), State::kSafe);
  EXPECT_EQ(says_now(m), heard::kAtSafePlace);
  b.team.state(0, heard::kLeaderSurveying, b.clock.now());
  tick();
  ASSERT_EQ(m.state(), State::kSurvey);
  EXPECT_EQ(says_now(m), heard::kNothing);
  for (int leg = 0; leg < 2; ++leg) {
    tick();
    drive_leg();
    tick();
  }
  ASSERT_EQ(m.state(), State::kDone);
  EXPECT_EQ(says_now(m), heard::kArrived);
  b.team.in_touch[0] = false;
  tick(6.0);
  ASSERT_EQ(m.state(), State::kBackup);
  EXPECT_EQ(says_now(m), heard::kNothing);
}

TEST_F(RmFollowerTest, DiscardsWhileItsLeaderPlans) {
  b.team.state(0, heard::kLeaderPlanning, b.clock.now());
  EXPECT_TRUE(m.discarding());
  b.team.state(0, heard::kLeaderDirecting, b.clock.now());
  EXPECT_FALSE(m.discarding());
}

}  // namespace
}  // namespace commap::firmware
