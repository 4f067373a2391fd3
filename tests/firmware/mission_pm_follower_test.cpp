// PmFollower's state machine on the mission bench: a directive acked (every copy), the drive to
// its target, the wait there, step (6) on a missed deadline or a silent leader, the hold near a
// replanning leader.
#include "firmware/mission/pm_follower.hpp"

#include <gtest/gtest.h>

#include "tests/firmware/mission_bench.hpp"

namespace commap::firmware {
namespace {

using testing::MissionBench;
using testing::says_now;
namespace heard = testing::heard;
using State = PmFollower::State;

struct PmFollowerTest : ::testing::Test {
  MissionBench b;
  PmFollower m{b.services(1)};
  void SetUp() override { m.enter(b.clock.now()); }
  void tick(double s = 0.1) {
    b.advance_s(s);
    m.run(b.clock.now());
  }
  wire::DirectiveMsg directive(std::uint32_t id, double deadline_in_s) const {
    wire::DirectiveMsg d;
    d.plan_id = id;
    d.follower = 1;
    d.target = {8.0, 1.0};
    d.backup = {3.0, 3.0};
    d.deadline_ms = static_cast<std::int64_t>(deadline_in_s * 1000.0);  // the mission started now
    return d;
  }
  static void found_path(Job& j) {
    j.ok = true;
    j.path = MissionBench::path(j.from, j.to);
  }
};

TEST_F(PmFollowerTest, WaitsThenDrivesToTheTargetOfADirective) {
  b.team.state(0, heard::kLeaderConnecting, b.clock.now());
  tick();
  EXPECT_EQ(m.state(), State::kWaiting);
  m.on_directive(directive(4, 60.0), b.clock.now());
  EXPECT_EQ(b.team.count<wire::AckMsg>(), 1);
  EXPECT_EQ(b.team.last<wire::AckMsg>().plan_id, 4u);
  EXPECT_EQ(m.state(), State::kDriving);
  tick();  // asks for the path
  ASSERT_EQ(b.jobs.job().kind, JobKind::kPath);
  EXPECT_DOUBLE_EQ(b.jobs.job().to.x, 8.0);
  ASSERT_TRUE(b.finish_job(found_path));
  tick();
  EXPECT_TRUE(b.drive.active());
  b.arrive();
  b.team.state(0, heard::kNothing, b.clock.now());
  tick();
  EXPECT_EQ(m.state(), State::kArrived);
  EXPECT_EQ(m.mode(), Mode::kArrived);
}

TEST_F(PmFollowerTest, EveryCopyIsAckedAndALaterCopyMovesTheDeadlineOn) {
  m.on_directive(directive(4, 30.0), b.clock.now());
  const hal::Nanos first = m.deadline();
  m.on_directive(directive(4, 40.0), b.clock.now());
  EXPECT_EQ(b.team.count<wire::AckMsg>(), 2);
  EXPECT_EQ(m.deadline(), first + seconds(10.0));
  m.on_directive(directive(4, 20.0), b.clock.now());  // an old copy: not earlier
  EXPECT_EQ(m.deadline(), first + seconds(10.0));
}

// It drives off at once, so the leader's resends soon stop reaching it: the ack goes out again
// every second for 10 s, and not for an old copy of the same directive.
TEST_F(PmFollowerTest, TheAckOfANewDirectiveIsRepeatedForTenSeconds) {
  b.team.state(0, heard::kLeaderDirecting, b.clock.now());
  m.on_directive(directive(4, 60.0), b.clock.now());
  EXPECT_EQ(b.team.count<wire::AckMsg>(), 1);
  for (int i = 0; i < 150; ++i) tick(0.1);  // 15 s
  EXPECT_EQ(b.team.count<wire::AckMsg>(), 10);  // at 1, 2, ... 9 s, and the first
  EXPECT_EQ(b.counters.acks_repeated, 9u);
  for (const wire::Body& body : b.team.sent)
    if (std::holds_alternative<wire::AckMsg>(body)) {
      EXPECT_EQ(std::get<wire::AckMsg>(body).plan_id, 4u);
    }
  m.on_directive(directive(4, 60.0), b.clock.now());  // a resend: acked once, no new repeats
  for (int i = 0; i < 50; ++i) tick(0.1);
  EXPECT_EQ(b.team.count<wire::AckMsg>(), 11);
}

TEST_F(PmFollowerTest, ADirectiveAlreadyPastItsDeadlineIsCountedStale) {
  b.advance_s(5.0);
  m.on_directive(directive(4, 1.0), b.clock.now());
  EXPECT_EQ(b.counters.directives_stale, 1u);
}

TEST_F(PmFollowerTest, ASilentLeaderSendsItToItsBackup) {
  m.on_directive(directive(4, 600.0), b.clock.now());
  b.team.state(0, heard::kLeaderDirecting, b.clock.now());
  tick();
  ASSERT_TRUE(b.finish_job(found_path));
  tick();
  ASSERT_EQ(m.state(), State::kDriving);
  for (int i = 0; i < 20 && m.state() == State::kDriving; ++i) tick(1.0);
  EXPECT_EQ(m.state(), State::kBackup);
  EXPECT_EQ(b.counters.leader_silences, 1u);
  EXPECT_EQ(b.counters.backups_taken, 1u);
  EXPECT_FALSE(b.drive.active());
  tick();  // the path to the backup
  ASSERT_EQ(b.jobs.job().kind, JobKind::kPath);
  EXPECT_DOUBLE_EQ(b.jobs.job().to.x, 3.0);
  ASSERT_TRUE(b.finish_job(found_path));
  tick();
  EXPECT_TRUE(b.drive.active());
  // The leader heard again, replanning: it holds where the link is.
  b.team.in_touch[0] = true;
  b.team.state(0, heard::kLeaderPlanning, b.clock.now());
  EXPECT_TRUE(m.discarding());
  tick();
  EXPECT_FALSE(b.drive.active());
  EXPECT_EQ(b.counters.backup_holds, 1u);
  EXPECT_EQ(m.state(), State::kBackup);
  // A new directive ends step (6).
  m.on_directive(directive(5, 600.0), b.clock.now());
  EXPECT_EQ(m.state(), State::kDriving);
}

TEST_F(PmFollowerTest, AtTheTargetALeaderHeardReplanningIsNotLate) {
  m.on_directive(directive(4, 2.0), b.clock.now());
  b.team.state(0, heard::kNothing, b.clock.now());
  tick();
  ASSERT_TRUE(b.finish_job([](Job& j) { j.ok = false; }));  // unreachable: it waits where it is
  tick();
  ASSERT_EQ(m.state(), State::kArrived);
  b.team.state(0, heard::kLeaderPlanning, b.clock.now());
  tick(3.0);  // past the deadline, but the leader replans
  EXPECT_EQ(m.state(), State::kArrived);
  b.team.state(0, heard::kNothing, b.clock.now());
  tick();
  EXPECT_EQ(m.state(), State::kBackup);
  EXPECT_EQ(b.counters.deadlines_missed, 1u);
}

// What its state message tells its leader: nothing until it is at its target, then arrived (and
// waiting there); nothing on its way to its backup.
TEST_F(PmFollowerTest, SaysItsFactsInEachStep) {
  tick();
  ASSERT_EQ(m.state(), State::kWaiting);
  EXPECT_EQ(says_now(m), heard::kNothing);
  m.on_directive(directive(4, 30.0), b.clock.now());
  b.team.state(0, heard::kLeaderDirecting, b.clock.now());
  tick();
  ASSERT_TRUE(b.finish_job(found_path));
  tick();
  ASSERT_EQ(m.state(), State::kDriving);
  EXPECT_EQ(says_now(m), heard::kNothing);
  b.arrive();
  tick();
  ASSERT_EQ(m.state(), State::kArrived);
  EXPECT_EQ(says_now(m), heard::kArrived);
  b.team.state(0, heard::kNothing, b.clock.now());
  tick(31.0);  // past the deadline, the leader not replanning
  ASSERT_EQ(m.state(), State::kBackup);
  EXPECT_EQ(says_now(m), heard::kNothing);
}

// What it reads of its leader: the readings are discarded only while the leader plans; any step
// of its replanning (waiting to hear it, planning, directing) keeps it waiting at its target.
TEST_F(PmFollowerTest, ReadsItsLeadersFacts) {
  EXPECT_FALSE(m.discarding());  // a leader never heard says nothing
  b.team.state(0, heard::kLeaderConnecting, b.clock.now());
  EXPECT_FALSE(m.discarding());
  b.team.state(0, heard::kLeaderPlanning, b.clock.now());
  EXPECT_TRUE(m.discarding());
  b.team.state(0, heard::kLeaderDirecting, b.clock.now());
  EXPECT_FALSE(m.discarding());
  m.on_directive(directive(4, 2.0), b.clock.now());
  tick();
  ASSERT_TRUE(b.finish_job([](Job& j) { j.ok = false; }));  // unreachable: it waits where it is
  tick();
  ASSERT_EQ(m.state(), State::kArrived);
  for (const unsigned replanning : {heard::kLeaderConnecting, heard::kLeaderPlanning, heard::kLeaderDirecting}) {
    b.team.state(0, replanning, b.clock.now());
    tick(3.0);  // past the deadline
    EXPECT_EQ(m.state(), State::kArrived) << replanning;
  }
  b.team.state(0, heard::kArrived, b.clock.now());  // at its target, not replanning
  tick();
  EXPECT_EQ(m.state(), State::kBackup);
}

}  // namespace
}  // namespace commap::firmware
