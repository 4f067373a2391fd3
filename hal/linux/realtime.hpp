// The loop thread's real-time settings on Linux: lock the process's memory (mlockall), run the
// calling thread SCHED_FIFO, or lower a thread beside the loop. Each returns an Error naming the
// call, the reason and what grants it.
#pragma once

#include "common/result.hpp"

namespace commap::hal {

// mlockall(MCL_CURRENT | MCL_FUTURE): every page now and later stays in RAM, so the loop never
// waits for a page fault to disk.
Status lock_memory();
// The calling thread (only it: threads it starts later inherit the policy, so call it after
// starting the workers) runs SCHED_FIFO at `priority` (1..99).
Status set_fifo_priority(int priority);
// The calling thread (only it) yields the CPU to the loop: SCHED_BATCH at nice `nice` (0..19).
// Lowering one's own priority needs no privilege. For the threads beside the loop (planning
// jobs, the station refresher), so that on a loaded machine the loop, not a fit of hundreds of
// milliseconds, gets the core when its period starts.
Status lower_this_thread(int nice);

}  // namespace commap::hal
