// commap-sitl: the real robot binary on the bench, N of them against emulated Kobukis and the
// simulated world's signal; see tools/README.md ("commap-sitl").
#include "tools/commap-sitl/bench.hpp"
#include "tools/commap-sitl/options.hpp"
#include "tools/lib/cli.hpp"

int main(int argc, char** argv) {
  commap::sitl::SitlOptions o;
  if (const auto code = commap::sitl::parse_options(argc, argv, &o)) return *code;
  return commap::tools::finish_stdout("commap-sitl", commap::sitl::run_bench(o));
}
