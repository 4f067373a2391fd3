// The real monotonic clock: time moves forward, and the absolute sleep wakes at (not before)
// its deadline.
#include <gtest/gtest.h>

#include "hal/linux/monotonic_clock.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal {
namespace {

TEST(MonotonicClock, NeverGoesBackwards) {
  MonotonicClock clock;
  Nanos prev = clock.now();
  EXPECT_GT(prev, 0);
  for (int i = 0; i < 10000; ++i) {
    const Nanos t = clock.now();
    ASSERT_GE(t, prev);
    prev = t;
  }
}

TEST(MonotonicClock, SleepUntilWakesAtOrAfterTheDeadline) {
  MonotonicClock clock;
  const Nanos start = clock.now();
  const Nanos deadline = start + 3 * kNanosPerMilli;
  clock.sleep_until(deadline);
  const Nanos woke = clock.now();
  EXPECT_GE(woke, deadline);
  // A deadline in the past returns at once (well under the 3 ms above even on a loaded box).
  const Nanos before = clock.now();
  clock.sleep_until(start);
  EXPECT_LT(clock.now() - before, 2 * kNanosPerMilli);
}

TEST(MonotonicClock, DoesNotAllocate) {
  MonotonicClock clock;
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  const Nanos t = clock.now();
  clock.sleep_until(t + 1000);
  EXPECT_EQ(wire.violations(), 0u);
}

}  // namespace
}  // namespace commap::hal

#include "hal/linux/thread_cpu_clock.hpp"

namespace commap::hal {
namespace {

TEST(ThreadCpuClock, CountsComputingNotSleeping) {
  ThreadCpuClock cpu;
  MonotonicClock wall;
  const Nanos c0 = cpu.now();
  wall.sleep_until(wall.now() + 50 * kNanosPerMilli);
  const Nanos slept = cpu.now() - c0;
  EXPECT_LT(slept, 10 * kNanosPerMilli);  // asleep, the thread used (almost) no CPU
  volatile double x = 0;
  const Nanos c1 = cpu.now();
  for (int i = 0; i < 20'000'000; ++i) x = x + 1e-9 * i;
  EXPECT_GT(cpu.now() - c1, 1 * kNanosPerMilli);  // computing, it did
}

}  // namespace
}  // namespace commap::hal
