// Tests of the control loop's task table (firmware/loop/): rates, budgets and overruns, slips,
// the loop watchdog, percentiles within their bin width, the timing report, and no allocation.
// Tasks "take time" by advancing the virtual clock.
#include "firmware/loop/scheduler.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "hal/fake/virtual_clock.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::firmware {
namespace {

using hal::kNanosPerMilli;

struct Ctx {
  hal::VirtualClock* clock = nullptr;
  hal::Nanos fast_cost = 100'000;    // 0.1 ms
  hal::Nanos slow_cost = 3'000'000;  // 3 ms
  int fast = 0, slow = 0, rare = 0;
};

void fast_task(void* c) {
  auto* x = static_cast<Ctx*>(c);
  ++x->fast;
  x->clock->advance(x->fast_cost);
}
void slow_task(void* c) {
  auto* x = static_cast<Ctx*>(c);
  ++x->slow;
  x->clock->advance(x->slow_cost);
}
void rare_task(void* c) { ++static_cast<Ctx*>(c)->rare; }

constexpr TaskSpec kTable[] = {
    {"read_hal", fast_task, 50, 500},
    {"plan", slow_task, 10, 2000},  // 3 ms against a 2 ms budget: every run overruns
    {"telemetry", rare_task, 1, 100},
};

TEST(Scheduler, RunsEachTaskAtItsRate) {
  hal::VirtualClock clock(0, hal::VirtualClock::SleepPolicy::kAdvance);
  Ctx ctx;
  ctx.clock = &clock;
  Scheduler s(kTable, SchedulerConfig{}, clock, &ctx);
  for (int i = 0; i < 500; ++i) s.tick();  // 10 s at 50 Hz
  EXPECT_EQ(ctx.fast, 500);
  EXPECT_EQ(ctx.slow, 100);
  EXPECT_EQ(ctx.rare, 10);
  EXPECT_EQ(clock.now(), 500 * 20 * kNanosPerMilli);  // the loop kept its period exactly
  EXPECT_EQ(s.late_periods(), 0u);
  EXPECT_FALSE(s.watchdog_tripped());
  EXPECT_EQ(s.stats(0).overruns(), 0u);
  EXPECT_EQ(s.stats(1).overruns(), 100u);
  EXPECT_EQ(s.stats(1).max_ns(), 3'000'000);
  EXPECT_EQ(s.stats(1).min_ns(), 3'000'000);
  EXPECT_EQ(s.stats(0).slips(), 0u);
}

TEST(Scheduler, ALateLoopCountsSlipsAndTripsTheWatchdog) {
  hal::VirtualClock clock(0, hal::VirtualClock::SleepPolicy::kAdvance);
  Ctx ctx;
  ctx.clock = &clock;
  ctx.fast_cost = 45 * kNanosPerMilli;  // more than two periods every tick
  Scheduler s(kTable, SchedulerConfig{}, clock, &ctx);
  for (int i = 0; i < 4; ++i) s.tick();
  EXPECT_FALSE(s.watchdog_tripped());  // 3 late periods so far (the first tick is on time)
  for (int i = 0; i < 3; ++i) s.tick();
  EXPECT_TRUE(s.watchdog_tripped());
  EXPECT_GE(s.late_periods(), 5u);
  EXPECT_GT(s.stats(0).slips(), 0u);
  EXPECT_EQ(s.loop_stats().overruns(), s.ticks());
  // Back on time: the watchdog stays tripped until reset, and then stays clear.
  ctx.fast_cost = 0;
  s.tick();
  s.tick();
  EXPECT_TRUE(s.watchdog_tripped());
  s.reset_watchdog();
  for (int i = 0; i < 10; ++i) s.tick();
  EXPECT_FALSE(s.watchdog_tripped());
}

// The period as it happened, start to start: exact in virtual time, and a slow tick shows as a
// long period (an overrun of the period) and, past a whole period, a late one.
TEST(Scheduler, MeasuresThePeriodStartToStart) {
  hal::VirtualClock clock(0, hal::VirtualClock::SleepPolicy::kAdvance);
  Ctx ctx;
  ctx.clock = &clock;
  Scheduler s(kTable, SchedulerConfig{}, clock, &ctx);
  for (int i = 0; i < 100; ++i) s.tick();
  EXPECT_EQ(s.period_stats().runs(), 99u);
  EXPECT_EQ(s.period_stats().min_ns(), 20 * kNanosPerMilli);
  EXPECT_EQ(s.period_stats().max_ns(), 20 * kNanosPerMilli);
  EXPECT_EQ(s.period_stats().overruns(), 0u);
  ctx.fast_cost = 25 * kNanosPerMilli;  // one tick's work longer than a period
  s.tick();
  ctx.fast_cost = 100'000;
  for (int i = 0; i < 10; ++i) s.tick();
  EXPECT_GE(s.period_stats().max_ns(), 25 * kNanosPerMilli);
  EXPECT_GE(s.period_stats().overruns(), 1u);
  EXPECT_NEAR(static_cast<double>(s.period_stats().quantile_ns(0.5)), 20e6, 0.091 * 20e6);
  // The one long tick (25 ms, with the 3 ms plan when due) made the next period start 5 to 8 ms
  // late; the others started on time (the first bin's edge, 0.1 us).
  EXPECT_GE(s.wake_stats().max_ns(), 5 * kNanosPerMilli);
  EXPECT_LE(s.wake_stats().max_ns(), 8 * kNanosPerMilli);
  EXPECT_LE(s.wake_stats().quantile_ns(0.5), 1000);
  char buf[4096];
  const std::string r(buf, s.report(buf));
  EXPECT_NE(r.find("period             50      20000"), std::string::npos) << r;
  EXPECT_NE(r.find("loop work"), std::string::npos) << r;
}

TEST(TaskStats, PercentilesAreWithinTheirBinWidth) {
  TaskStats st;
  for (int i = 1; i <= 1000; ++i) st.record(i * 1000, false);  // 1 us .. 1 ms
  EXPECT_EQ(st.runs(), 1000u);
  EXPECT_EQ(st.min_ns(), 1000);
  EXPECT_EQ(st.max_ns(), 1'000'000);
  EXPECT_NEAR(st.mean_ns(), 500'500.0, 1e-6);
  EXPECT_NEAR(static_cast<double>(st.quantile_ns(0.5)), 500'000.0, 0.091 * 500'000.0);
  EXPECT_NEAR(static_cast<double>(st.quantile_ns(0.99)), 990'000.0, 0.091 * 990'000.0);
  EXPECT_LE(st.quantile_ns(0.99), st.max_ns());
  TaskStats empty;
  EXPECT_EQ(empty.quantile_ns(0.5), 0);
  EXPECT_EQ(empty.min_ns(), 0);
}

TEST(Scheduler, ReportNamesEveryTaskWithItsFigures) {
  hal::VirtualClock clock(0, hal::VirtualClock::SleepPolicy::kAdvance);
  Ctx ctx;
  ctx.clock = &clock;
  Scheduler s(kTable, SchedulerConfig{}, clock, &ctx);
  for (int i = 0; i < 50; ++i) s.tick();
  char buf[2048];
  const std::size_t n = s.report(buf);
  const std::string r(buf, n);
  EXPECT_EQ(std::strlen(buf), n);
  for (const char* name : {"read_hal", "plan", "telemetry", "loop", "budget_us", "p99_us", "overruns", "slips"})
    EXPECT_NE(r.find(name), std::string::npos) << name << "\n" << r;
  // plan: budget 2000 us, p50 near 3000 us, 10 overruns in one second.
  EXPECT_NE(r.find("plan               10       2000"), std::string::npos) << r;
  EXPECT_NE(r.find("3000.0"), std::string::npos) << r;
  // A short buffer is cut, NUL-terminated, never overrun.
  char small[40];
  std::memset(small, 'x', sizeof small);
  const std::size_t m = s.report(small);
  EXPECT_EQ(m, sizeof small - 1);
  EXPECT_EQ(small[sizeof small - 1], '\0');
}

TEST(Scheduler, TicksDoNotAllocate) {
  hal::VirtualClock clock(0, hal::VirtualClock::SleepPolicy::kAdvance);
  Ctx ctx;
  ctx.clock = &clock;
  Scheduler s(kTable, SchedulerConfig{}, clock, &ctx);
  char buf[2048];
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  for (int i = 0; i < 1000; ++i) s.tick();
  (void)s.report(buf);
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_EQ(ctx.fast, 1000);
}

// The task table is compiled in, so a table the scheduler cannot run is a programming error:
// it aborts, naming the fault, rather than return an error no run can produce (scheduler.hpp).
TEST(SchedulerDeathTest, ATableItCannotRunIsABrokenInvariant) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  hal::VirtualClock clock(0, hal::VirtualClock::SleepPolicy::kAdvance);
  Ctx ctx;
  TaskSpec too_many[Scheduler::kMaxTasks + 1];
  for (TaskSpec& t : too_many) t = kTable[0];
  EXPECT_DEATH(Scheduler(too_many, SchedulerConfig{}, clock, &ctx), "25 tasks, more than kMaxTasks \\(24\\)");
  const TaskSpec no_function[] = {{"idle", nullptr, 10, 100}};
  EXPECT_DEATH(Scheduler(no_function, SchedulerConfig{}, clock, &ctx), "task idle has no function");
  const TaskSpec too_fast[] = {{"read_hal", fast_task, 100, 500}};
  EXPECT_DEATH(Scheduler(too_fast, SchedulerConfig{}, clock, &ctx), "task read_hal: rate 100 Hz is outside 1..50");
  const TaskSpec never[] = {{"telemetry", rare_task, 0, 100}};
  EXPECT_DEATH(Scheduler(never, SchedulerConfig{}, clock, &ctx), "task telemetry: rate 0 Hz is outside 1..50");
  SchedulerConfig stopped;
  stopped.loop_hz = 0;
  EXPECT_DEATH(Scheduler({}, stopped, clock, &ctx), "loop rate 0 Hz is below 1 Hz");
}

}  // namespace
}  // namespace commap::firmware
