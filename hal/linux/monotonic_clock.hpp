// The real clock: CLOCK_MONOTONIC (never jumps with wall-clock changes) and an absolute
// clock_nanosleep, so a loop that sleeps until start + k * period keeps its rate.
#pragma once

#include "hal/clock.hpp"

namespace commap::hal {

class MonotonicClock final : public Clock {
 public:
  Nanos now() const override;
  // Sleeps until the deadline; a signal that interrupts the sleep resumes it.
  void sleep_until(Nanos deadline) override;
};

}  // namespace commap::hal
