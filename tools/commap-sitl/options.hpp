// commap-sitl's settings and command line: the team and world (as commap-sim takes them), the
// faults to inject into the real processes, and the supervisor that stands in for systemd.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tools/commap-sim/options.hpp"

namespace commap::sitl {

struct SitlOptions {
  // The team and the world, in commap-sim's terms (robots, strategy, minutes, seed, env,
  // signal): the same mission config and starts as the simulator gives them.
  sim::SimOptions team;
  std::string out_dir = "out/sitl";
  std::string commap;                   // the robot binary; empty: `commap` next to this program
  std::vector<sim::Kill> kills;         // --kill ID@MIN: SIGKILL (kill -9)
  std::vector<sim::Kill> sigstops;      // --sigstop ID@MIN: SIGSTOP (a hung process)
  std::vector<sim::Kill> sigconts;      // --sigcont ID@MIN: SIGCONT (it goes on, if the watchdog let it live)
  std::vector<sim::Kill> forged;        // --forge ID@MIN: one forged datagram to that robot
  std::vector<double> reports_at;       // --report-at MIN: SIGUSR1 to every robot
  double watchdog_s = 1.0;              // the unit's WatchdogSec; 0: no watchdog
  bool stop_helper = true;              // the unit's ExecStopPost (commap --stop-base)
  int fifo_priority = 0;                // each robot's realtime.fifo_priority (0: the normal scheduler)
  bool quiet = false;
  double progress_s = 10.0;             // a progress line this often (wall seconds)
};

// Parses argv into *out. nullopt: go on; else the exit code (0 after --help, 2 bad usage).
std::optional<int> parse_options(int argc, char** argv, SitlOptions* out);

}  // namespace commap::sitl
