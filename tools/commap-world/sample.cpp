// commap-world sample: simulated readings between random free pairs within R_c, as CSV for the
// communication-map tools (x_src,y_src,x_dst,y_dst,rssi_dbm).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>

#include "planning/free_space.hpp"
#include "hal/fake/signal_model.hpp"
#include "tools/commap-world/world.hpp"

namespace commap::world {

int run_sample(const Common& c, int readings, int robots, const std::string& out) {
  auto w = load_world(c);
  if (!w) return 1;
  const planning::OccupancyGrid& g = w->map.grid;
  const planning::FreeSpace fs(g);
  const hal::fake::SignalWorld sw(g, w->params);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(out.c_str(), "w"), &std::fclose);
  if (!f) {
    std::fprintf(stderr, "commap-world: -o %s: cannot write: %s\n", out.c_str(), std::strerror(errno));
    return 1;
  }
  std::fprintf(f.get(), "x_src,y_src,x_dst,y_dst,rssi_dbm\n");
  std::mt19937_64 rng(c.seed);
  hal::fake::NormalSource noise(c.seed ^ 0x5eed5eed5eedULL);
  std::uniform_int_distribution<int> pick(0, robots - 1);
  long drawn = 0, silent = 0, written = 0;
  const long max_draws = 100L * readings + 1000;
  while (written < readings && drawn < max_draws) {
    const auto pr = sample_pair(fs, w->params.range_m, rng);
    if (!pr) break;
    ++drawn;
    // The transmitting robot (its offset applies); the receiver is another one when there are.
    const int tx = pick(rng);
    const auto r = sw.reading(pr->first, pr->second, tx, noise);
    if (!r) {
      ++silent;
      continue;
    }
    std::fprintf(f.get(), "%.3f,%.3f,%.3f,%.3f,%.2f\n", pr->first.x, pr->first.y, pr->second.x, pr->second.y, *r);
    ++written;
  }
  if (std::fclose(f.release()) != 0) {
    std::fprintf(stderr, "commap-world: -o %s: write failed: %s\n", out.c_str(), std::strerror(errno));
    return 1;
  }
  std::printf("wrote %s: %ld readings from %ld pairs drawn within %g m (%ld below the %g dBm cutoff), seed %llu\n",
              out.c_str(), written, drawn, w->params.range_m, silent, w->params.cutoff_dbm,
              static_cast<unsigned long long>(c.seed));
  if (written < readings) {
    std::fprintf(stderr, "commap-world: only %ld of %d readings: too few free pairs hear each other\n", written,
                 readings);
    return 1;
  }
  return 0;
}

}  // namespace commap::world
