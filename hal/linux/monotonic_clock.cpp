// CLOCK_MONOTONIC through clock_gettime / clock_nanosleep(TIMER_ABSTIME).
#include "hal/linux/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

namespace commap::hal {

Nanos MonotonicClock::now() const {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<Nanos>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec;
}

void MonotonicClock::sleep_until(Nanos deadline) {
  if (deadline <= 0) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / kNanosPerSecond);
  ts.tv_nsec = static_cast<long>(deadline % kNanosPerSecond);
  // clock_nanosleep returns the error number (not -1/errno); EINTR means "resume".
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace commap::hal
