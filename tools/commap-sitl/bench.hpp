// The bench itself: N real `commap` processes, each on a Kobuki emulator behind a pty and a signal
// feed, stepped in real time; the faults asked for; a supervisor that does what systemd does on
// a robot (the unit's watchdog, its ExecStopPost stop helper); then the outputs and a picture.
#pragma once

#include "tools/commap-sitl/options.hpp"

namespace commap::sitl {

// Runs the bench; returns the exit code (0, 1; options are already checked).
int run_bench(const SitlOptions& options);

}  // namespace commap::sitl
