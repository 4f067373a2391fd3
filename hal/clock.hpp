// The clock interface every loop uses: monotonic time in nanoseconds and an absolute sleep.
// Real robots use hal/linux/monotonic_clock.hpp; the simulator uses hal/fake/virtual_clock.hpp.
#pragma once

#include <cstdint>

namespace commap::hal {

// Monotonic nanoseconds since an arbitrary origin fixed for the life of the clock.
using Nanos = std::int64_t;

inline constexpr Nanos kNanosPerMilli = 1'000'000;
inline constexpr Nanos kNanosPerSecond = 1'000'000'000;

class Clock {
 public:
  virtual ~Clock() = default;
  // Current monotonic time. Never goes backwards; never allocates.
  virtual Nanos now() const = 0;
  // Blocks until now() >= deadline (returns at once if it already is). Absolute, so a periodic
  // loop that sleeps until start + k * period does not drift.
  virtual void sleep_until(Nanos deadline) = 0;
};

}  // namespace commap::hal
