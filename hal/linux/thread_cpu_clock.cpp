// CLOCK_THREAD_CPUTIME_ID through clock_gettime.
#include "hal/linux/thread_cpu_clock.hpp"

#include <ctime>

namespace commap::hal {

Nanos ThreadCpuClock::now() const {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<Nanos>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec;
}

}  // namespace commap::hal
