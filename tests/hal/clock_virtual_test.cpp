// The simulator's virtual clock: moves only when told, never backwards, and its sleep policy
// does what its header says.
#include <gtest/gtest.h>

#include "hal/fake/virtual_clock.hpp"

namespace commap::hal {
namespace {

TEST(VirtualClock, MovesOnlyWhenAdvanced) {
  VirtualClock clock(5 * kNanosPerSecond);
  EXPECT_EQ(clock.now(), 5 * kNanosPerSecond);
  EXPECT_TRUE(clock.advance(250 * kNanosPerMilli));
  EXPECT_EQ(clock.now(), 5'250 * kNanosPerMilli);
  EXPECT_TRUE(clock.advance_to(6 * kNanosPerSecond));
  EXPECT_EQ(clock.now(), 6 * kNanosPerSecond);
}

TEST(VirtualClock, RefusesToGoBackwards) {
  VirtualClock clock(1000);
  EXPECT_FALSE(clock.advance(-1));
  EXPECT_FALSE(clock.advance_to(999));
  EXPECT_EQ(clock.now(), 1000);
  EXPECT_TRUE(clock.advance_to(1000));  // standing still is fine
}

TEST(VirtualClock, DefaultSleepReturnsImmediatelyAndRecordsTheDeadline) {
  VirtualClock clock(100);
  clock.sleep_until(5000);
  EXPECT_EQ(clock.now(), 100);
  EXPECT_EQ(clock.latest_sleep_deadline(), 5000);
  EXPECT_EQ(clock.sleeps(), 1u);
}

TEST(VirtualClock, AdvancingSleepMovesTimeToTheDeadlineButNeverBack) {
  VirtualClock clock(100, VirtualClock::SleepPolicy::kAdvance);
  clock.sleep_until(5000);
  EXPECT_EQ(clock.now(), 5000);
  clock.sleep_until(10);  // in the past: no change
  EXPECT_EQ(clock.now(), 5000);
  EXPECT_EQ(clock.sleeps(), 2u);
}

TEST(VirtualClock, PeriodicLoopOverTheInterfaceKeepsItsRate) {
  VirtualClock clock(0, VirtualClock::SleepPolicy::kAdvance);
  Clock& c = clock;
  const Nanos period = 20 * kNanosPerMilli;
  const Nanos start = c.now();
  for (int k = 1; k <= 50; ++k) c.sleep_until(start + k * period);
  EXPECT_EQ(c.now(), kNanosPerSecond);
}

}  // namespace
}  // namespace commap::hal
