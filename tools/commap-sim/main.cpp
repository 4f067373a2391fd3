// commap-sim: N commap firmware instances in one process over simulated boards, in lockstep
// virtual time; see tools/README.md ("commap-sim").
#include "tools/commap-sim/options.hpp"
#include "tools/commap-sim/simulation.hpp"
#include "tools/lib/cli.hpp"

int main(int argc, char** argv) {
  commap::sim::SimOptions o;
  if (const auto code = commap::sim::parse_options(argc, argv, &o)) return *code;
  return commap::tools::finish_stdout("commap-sim", commap::sim::run_simulation(o));
}
