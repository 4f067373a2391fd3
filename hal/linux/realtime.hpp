// The loop thread's real-time settings on Linux: lock the process's memory (mlockall) and run the
// calling thread SCHED_FIFO. Each returns an Error naming the call, the reason and what grants it.
#pragma once

#include "common/result.hpp"

namespace commap::hal {

// mlockall(MCL_CURRENT | MCL_FUTURE): every page now and later stays in RAM, so the loop never
// waits for a page fault to disk.
Status lock_memory();
// The calling thread (only it: threads it starts later inherit the policy, so call it after
// starting the workers) runs SCHED_FIFO at `priority` (1..99).
Status set_fifo_priority(int priority);

}  // namespace commap::hal
