// The CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID) as a Clock, for timing work
// rather than waiting: a task timed with it costs what it computed, not the time the thread
// was preempted. The simulator times the firmware's tasks with it, so that its timing report
// says what each task costs whatever else the machine runs. It cannot sleep (sleep_until
// returns at once): never schedule with it.
#pragma once

#include "hal/clock.hpp"

namespace commap::hal {

class ThreadCpuClock final : public Clock {
 public:
  Nanos now() const override;
  void sleep_until(Nanos) override {}
};

}  // namespace commap::hal
