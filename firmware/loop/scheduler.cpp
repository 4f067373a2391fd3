// The task table's loop (see scheduler.hpp).
#include "firmware/loop/scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

namespace commap::firmware {
namespace {

// Says which invariant of the task table broke, then aborts (see the constructor's comment in
// scheduler.hpp for why this is not a Status).
[[noreturn, gnu::format(printf, 1, 2)]] void broken_invariant(const char* format, ...) {
  std::fputs("Scheduler: ", stderr);
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fputs(" (a broken invariant of the compiled-in task table)\n", stderr);
  std::abort();
}

}  // namespace

Scheduler::Scheduler(std::span<const TaskSpec> tasks, const SchedulerConfig& config, hal::Clock& clock,
                     void* context)
    : tasks_(tasks.first(std::min(tasks.size(), kMaxTasks))),
      config_(config),
      clock_(clock),
      context_(context),
      period_(hal::kNanosPerSecond / std::max(1, config.loop_hz)) {
  // A table too long for the fixed arrays, or a rate the loop cannot keep, is a programming
  // error in the constant table (scheduler.hpp): refuse to start rather than run something else.
  if (config_.loop_hz < 1) broken_invariant("loop rate %d Hz is below 1 Hz", config_.loop_hz);
  if (tasks.size() > kMaxTasks) broken_invariant("%zu tasks, more than kMaxTasks (%zu)", tasks.size(), kMaxTasks);
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const TaskSpec& t = tasks_[i];
    if (t.run == nullptr) broken_invariant("task %s has no function", t.name);
    if (t.rate_hz <= 0 || t.rate_hz > config_.loop_hz)
      broken_invariant("task %s: rate %d Hz is outside 1..%d (the loop's rate)", t.name, t.rate_hz, config_.loop_hz);
    every_[i] = std::max(1, static_cast<int>(std::lround(static_cast<double>(config_.loop_hz) / t.rate_hz)));
  }
}

void Scheduler::run_due() {
  const hal::Nanos start = clock_.now();
  // The timer is read once before the first task and once after each task that runs: a task's
  // time runs from the previous reading, so it also carries the few bookkeeping instructions
  // since then (tens of nanoseconds against budgets of hundreds of microseconds). Reading it
  // twice per task doubled the cost: in the simulator the timer is the thread's CPU clock, a
  // system call, and six robots' loops read it about ten million times in a 30-minute mission.
  const hal::Nanos timer_loop_start = timer_->now();
  hal::Nanos mark = timer_loop_start;
  if (!started_) {
    started_ = true;
    next_tick_ = start;
    for (std::size_t i = 0; i < tasks_.size(); ++i) due_[i] = start;
  }
  if (last_start_ >= 0) {
    const hal::Nanos p = start - last_start_;
    period_stats_.record(p, static_cast<double>(p) > (1.0 + kPeriodTolerance) * static_cast<double>(period_));
  }
  last_start_ = start;
  if (ticks_ > 0) wake_stats_.record(std::max<hal::Nanos>(0, start - next_tick_), start - next_tick_ >= period_);
  // The loop is late when it starts a period after the one it was due in.
  if (start - next_tick_ >= period_) {
    ++late_periods_;
    if (++consecutive_late_ >= config_.watchdog_periods) watchdog_ = true;
  } else {
    consecutive_late_ = 0;
  }
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const hal::Nanos now = clock_.now();
    if (now < due_[i]) continue;
    if (now - due_[i] >= period_) stats_[i].slip();
    const TaskSpec& t = tasks_[i];
    t.run(context_);
    const hal::Nanos end = timer_->now();
    const hal::Nanos elapsed = end - mark;
    mark = end;
    stats_[i].record(elapsed, elapsed > t.budget_us * 1000);
    // Next due: one interval after this one was due, but never in the past (no catch-up bursts).
    const hal::Nanos interval = every_[i] * period_;
    due_[i] = std::max(due_[i] + interval, now + interval - period_ / 2);
  }
  const hal::Nanos loop_time = mark - timer_loop_start;
  loop_.record(loop_time, loop_time > period_);
  ++ticks_;
  next_tick_ = std::max(next_tick_ + period_, start);
}

void Scheduler::tick() {
  run_due();
  clock_.sleep_until(next_tick_);
}

std::size_t Scheduler::report(std::span<char> out) const {
  if (out.empty()) return 0;
  std::size_t n = 0;
  // snprintf into the rest of out; n stops at out.size() - 1 when it is full.
  auto advance = [&](int w) {
    if (w > 0) n = std::min(out.size() - 1, n + static_cast<std::size_t>(w));
  };
  auto rest = [&] { return out.size() - n; };
  auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1000.0; };
  advance(std::snprintf(out.data() + n, rest(), "%-14s %6s %10s %10s %10s %10s %10s %9s %6s\n", "task", "rate", "budget_us", "p50_us", "p99_us",
      "max_us", "mean_us", "overruns", "slips"));
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const TaskStats& s = stats_[i];
    advance(std::snprintf(out.data() + n, rest(), "%-14s %6d %10lld %10.1f %10.1f %10.1f %10.1f %9llu %6llu\n", tasks_[i].name, tasks_[i].rate_hz,
        static_cast<long long>(tasks_[i].budget_us), us(s.quantile_ns(0.5)), us(s.quantile_ns(0.99)), us(s.max_ns()),
        s.mean_ns() / 1000.0, static_cast<unsigned long long>(s.overruns()), static_cast<unsigned long long>(s.slips())));
  }
  // The loop's own work per tick (all tasks and the bookkeeping): overruns are ticks whose work
  // took longer than a period; it has no slips of its own.
  advance(std::snprintf(out.data() + n, rest(), "%-14s %6d %10lld %10.1f %10.1f %10.1f %10.1f %9llu %6s\n", "loop work",
      config_.loop_hz, static_cast<long long>(period_ / 1000), us(loop_.quantile_ns(0.5)), us(loop_.quantile_ns(0.99)),
      us(loop_.max_ns()), loop_.mean_ns() / 1000.0, static_cast<unsigned long long>(loop_.overruns()), "-"));
  // The period: p50 and p99 are the nominal period plus the wake-up lateness at that percentile
  // (fine bins), max and mean the measured period start to start; overruns are periods more
  // than 10 % long, slips the late periods (started a whole period after they were due; 5 in a
  // row trip the watchdog).
  advance(std::snprintf(out.data() + n, rest(), "%-14s %6d %10lld %10.1f %10.1f %10.1f %10.1f %9llu %6llu\n", "period",
      config_.loop_hz, static_cast<long long>(period_ / 1000), us(period_ + wake_stats_.quantile_ns(0.5)),
      us(period_ + wake_stats_.quantile_ns(0.99)), us(period_stats_.max_ns()), period_stats_.mean_ns() / 1000.0,
      static_cast<unsigned long long>(period_stats_.overruns()), static_cast<unsigned long long>(late_periods_)));
  advance(std::snprintf(out.data() + n, rest(),
                        "(tasks: run time on the timer (CPU time on a robot and in the simulator), overruns over budget, "
                        "slips started a period late; loop work: one tick's work, "
                        "overruns over a period; period: p50/p99 the period plus the wake-up lateness at that percentile, "
                        "max/mean measured start to start, overruns over %.0f %% of it, slips = late periods)\n",
                        100.0 * (1.0 + kPeriodTolerance)));
  out[n] = '\0';
  return n;
}

}  // namespace commap::firmware
