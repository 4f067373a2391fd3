// The loop thread's real-time settings on Linux (see realtime.hpp).
#include "hal/linux/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace commap::hal {

Status lock_memory() {
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return Done{};
  const int e = errno;
  std::string why = std::string("mlockall: ") + std::strerror(e);
  if (e == EPERM || e == ENOMEM) why += " (needs CAP_IPC_LOCK, or a memlock limit above the process's size: LimitMEMLOCK=infinity)";
  return Error{why};
}

Status set_fifo_priority(int priority) {
  if (priority < sched_get_priority_min(SCHED_FIFO) || priority > sched_get_priority_max(SCHED_FIFO))
    return Error{"SCHED_FIFO priority " + std::to_string(priority) + " is outside 1..99"};
  sched_param p{};
  p.sched_priority = priority;
  // pthread_setschedparam returns the error instead of setting errno.
  const int e = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p);
  if (e == 0) return Done{};
  std::string why = "SCHED_FIFO priority " + std::to_string(priority) + ": " + std::strerror(e);
  if (e == EPERM) why += " (needs CAP_SYS_NICE, or an rtprio limit at least this high: LimitRTPRIO=)";
  return Error{why};
}

Status lower_this_thread(int nice) {
  sched_param p{};
  // SCHED_BATCH: never preempts a waking thread of the normal class (the loop) for its own sake.
  if (const int e = ::pthread_setschedparam(::pthread_self(), SCHED_BATCH, &p); e != 0)
    return Error{std::string("SCHED_BATCH: ") + std::strerror(e)};
  // On Linux the nice value is per thread: PRIO_PROCESS with the thread's id.
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  if (::setpriority(PRIO_PROCESS, tid, nice) != 0) return Error{std::string("setpriority: ") + std::strerror(errno)};
  return Done{};
}

}  // namespace commap::hal
