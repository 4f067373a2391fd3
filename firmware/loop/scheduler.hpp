// The control loop's task table, in the manner of ArduPilot's AP_Scheduler: a constant table of
// {name, function, rate, budget}; one tick per loop period runs every task that is due, times
// it, and keeps per-task statistics (TaskStats) and loop statistics in fixed memory. A loop
// that misses its deadline for several periods in a row trips the watchdog, which the safety
// task reads to stop the base.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/loop/task_stats.hpp"
#include "hal/clock.hpp"

namespace commap::firmware {

struct TaskSpec {
  const char* name;
  void (*run)(void* context);
  int rate_hz;                 // how often it runs; at most the loop's rate
  std::int64_t budget_us;      // a run longer than this is an overrun
};

struct SchedulerConfig {
  int loop_hz = 50;            // the Kobuki's feedback rate
  int watchdog_periods = 5;    // this many late periods in a row trip the watchdog
};

class Scheduler {
 public:
  static constexpr std::size_t kMaxTasks = 24;

  // `tasks` must outlive the scheduler (it is the constant table); rates must divide the loop
  // rate's period evenly enough (a task runs every round(loop_hz / rate_hz) ticks).
  // Aborts, naming the fault on stderr, on more than kMaxTasks tasks, a task without a function,
  // a rate outside 1..loop_hz or a loop rate below 1 Hz: a broken invariant, not bad input. The
  // table is compiled in (firmware/node.cpp's kTasks) and the config is no file's (Node passes
  // SchedulerConfig{}), so nothing a user gives can reach these; a Status would hand every
  // caller an error no run can produce. Tested by SchedulerDeathTest.
  Scheduler(std::span<const TaskSpec> tasks, const SchedulerConfig& config, hal::Clock& clock, void* context);

  // One loop period: runs the due tasks in table order, then sleeps until the next period.
  void tick();
  // Runs the due tasks without sleeping (for a simulator that owns the clock).
  void run_due();

  std::size_t task_count() const { return tasks_.size(); }
  const TaskSpec& task(std::size_t i) const { return tasks_[i]; }
  const TaskStats& stats(std::size_t i) const { return stats_[i]; }
  const TaskStats& loop_stats() const { return loop_; }
  // The loop's period as it happened, start to start (clock time: sleeps and preemption
  // included); an overrun is a period over the nominal by more than kPeriodTolerance.
  const TaskStats& period_stats() const { return period_stats_; }
  // How late each period started after it was due (the sleep's overshoot, preemption): the
  // period's jitter at microsecond resolution, which the period's own histogram (bins 9 % wide,
  // 1.8 ms at 20 ms) cannot give.
  const TaskStats& wake_stats() const { return wake_stats_; }
  static constexpr double kPeriodTolerance = 0.1;
  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t late_periods() const { return late_periods_; }
  bool watchdog_tripped() const { return watchdog_; }
  void reset_watchdog() { watchdog_ = false; consecutive_late_ = 0; }
  // Times the task runs with another clock than the one that schedules them: the simulator
  // schedules in virtual time, which stands still while a task runs, and times in real time.
  void set_timer(const hal::Clock* timer) { timer_ = timer != nullptr ? timer : &clock_; }
  hal::Nanos period() const { return period_; }

  // The timing report: one line per task with rate, budget, p50, p99, max, overruns and slips,
  // then the loop. Writes at most out.size() - 1 characters and a NUL; returns the length.
  std::size_t report(std::span<char> out) const;

 private:
  std::span<const TaskSpec> tasks_;
  SchedulerConfig config_;
  hal::Clock& clock_;
  const hal::Clock* timer_ = &clock_;
  void* context_;
  hal::Nanos period_;
  std::array<int, kMaxTasks> every_{};       // run every N ticks
  std::array<hal::Nanos, kMaxTasks> due_{};  // when each task is next due
  std::array<TaskStats, kMaxTasks> stats_{};
  TaskStats loop_;
  TaskStats period_stats_;
  TaskStats wake_stats_;
  hal::Nanos last_start_ = -1;
  hal::Nanos next_tick_ = 0;
  bool started_ = false;
  std::uint64_t ticks_ = 0, late_periods_ = 0;
  int consecutive_late_ = 0;
  bool watchdog_ = false;
};

}  // namespace commap::firmware
