// commap-world sample: simulated readings between random free pairs within R_c, as CSV for the
// communication-map tools (x_src,y_src,x_dst,y_dst,rssi_dbm); with --truth also the noiseless
// true mean (truth_dbm), with --truth-pairs a held-out test set (every pair drawn, with its
// truth_dbm and no reading) for commap-map score; with --walls the known map's wall count of
// each pair, for models fitted outside commap.
#include <signal.h>

#include <cstdio>
#include <filesystem>

#include "common/file_io.hpp"
#include "planning/free_space.hpp"
#include "planning/wall_count.hpp"
#include "hal/fake/signal_model.hpp"
#include "tools/commap-world/world.hpp"
#include "tools/lib/cli.hpp"

namespace commap::world {

namespace {

// Ctrl-C or SIGTERM while drawing: the loop stops at the next pair and the temporary files are
// removed (a large --pairs streams gigabytes into them, which a killed process left behind).
volatile sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal == 0) g_stop_signal = sig;
}

}  // namespace

int run_sample(const Common& c, int readings, int robots, SampleTruth truth, bool walls, const std::string& out,
               const std::string& censored_out) {
  const auto loaded = load_world(c);
  if (!loaded) {
    std::fprintf(stderr, "commap-world: %s\n", loaded.error().message.c_str());
    return tools::exit_status(loaded.error());
  }
  const World* w = &loaded.value();  // stays put: make_signal's model refers to its grid
  if (output_is_an_input(*w, c, out)) return tools::kExitBadInput;
  if (!censored_out.empty()) {
    if (output_is_an_input(*w, c, censored_out)) return tools::kExitBadInput;
    // However spelt: ./a.csv and a.csv, or a link and its file, also before that file exists.
    if (one_destination(censored_out, out)) {
      std::fprintf(stderr, "commap-world: --censored %s is also -o: give two files\n", censored_out.c_str());
      return tools::kExitUsage;
    }
  }
  const planning::OccupancyGrid& g = w->map.grid;
  const planning::FreeSpace fs(g);
  const auto sw = make_signal(*w);
  struct sigaction stop {};
  stop.sa_handler = on_stop_signal;
  sigemptyset(&stop.sa_mask);
  struct sigaction old_int {};
  ::sigaction(SIGINT, nullptr, &old_int);
  if (old_int.sa_handler != SIG_IGN) ::sigaction(SIGINT, &stop, nullptr);  // a background job's stays ignored
  ::sigaction(SIGTERM, &stop, nullptr);
  // Written under a temporary name and renamed only when complete: a failed run (too few pairs,
  // a full disk) leaves no file, or the old one, never a header-only or truncated CSV.
  AtomicFile f;
  if (Status s = f.open(out); !s) {
    std::fprintf(stderr, "commap-world: -o %s: cannot write: %s\n", out.c_str(), s.error().message.c_str());
    return tools::kExitBadInput;
  }
  const char* header = truth == SampleTruth::kPairsOnly ? "x_src,y_src,x_dst,y_dst,truth_dbm"
                       : truth == SampleTruth::kColumn  ? "x_src,y_src,x_dst,y_dst,rssi_dbm,truth_dbm"
                                                        : "x_src,y_src,x_dst,y_dst,rssi_dbm";
  std::fprintf(f.stream(), "%s%s\n", header, walls ? ",walls" : "");
  // --censored: the polls that got no reply, one line each, rssi_dbm = the cutoff they fell below.
  AtomicFile cf;
  if (!censored_out.empty()) {
    if (Status s = cf.open(censored_out); !s) {
      std::fprintf(stderr, "commap-world: --censored %s: cannot write: %s\n", censored_out.c_str(), s.error().message.c_str());
      return tools::kExitBadInput;
    }
    std::fprintf(cf.stream(), "x_src,y_src,x_dst,y_dst,rssi_dbm%s\n", truth == SampleTruth::kColumn ? ",truth_dbm" : "");
  }
  // The line's end: the wall count when asked for, then the newline.
  auto end_line = [&](const std::pair<Vec2, Vec2>& pr) {
    if (walls) std::fprintf(f.stream(), ",%d", planning::grid_wall_count(g, pr.first, pr.second));
    std::fputc('\n', f.stream());
  };
  SplitMix64 rng(c.seed);
  hal::fake::NormalSource noise(c.seed ^ 0x5eed5eed5eedULL);
  long drawn = 0, silent = 0, written = 0;
  const long max_draws = 100L * readings + 1000;
  while (written < readings && drawn < max_draws) {
    if (g_stop_signal != 0) {
      std::fprintf(stderr, "commap-world: interrupted (%s) after %ld of %d readings; nothing was written\n",
                   g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM", written, readings);
      return 128 + g_stop_signal;  // the files' destructors remove their temporary names
    }
    const auto pr = sample_pair(fs, w->params.range_m, rng);
    if (!pr) break;
    ++drawn;
    // The transmitting robot (its offset applies); the receiver is another one when there are.
    const int tx = static_cast<int>(rng.below(static_cast<std::uint64_t>(robots)));
    const double mean = sw->mean_dbm(pr->first, pr->second, tx);
    if (truth == SampleTruth::kPairsOnly) {
      // A test pair: no reading (so none is below the cutoff), the truth whatever it is.
      if (mean < w->params.cutoff_dbm) ++silent;
      std::fprintf(f.stream(), "%.3f,%.3f,%.3f,%.3f,%.3f", pr->first.x, pr->first.y, pr->second.x, pr->second.y, mean);
      end_line(*pr);
      ++written;
      continue;
    }
    const auto r = hal::fake::noisy_reading(w->params, mean, noise.next());
    if (!r) {
      ++silent;
      if (!censored_out.empty()) {
        std::fprintf(cf.stream(), "%.3f,%.3f,%.3f,%.3f,%.2f", pr->first.x, pr->first.y, pr->second.x, pr->second.y,
                     w->params.cutoff_dbm);
        if (truth == SampleTruth::kColumn) std::fprintf(cf.stream(), ",%.3f", mean);
        std::fputc('\n', cf.stream());
      }
      continue;
    }
    if (truth == SampleTruth::kColumn) {
      std::fprintf(f.stream(), "%.3f,%.3f,%.3f,%.3f,%.2f,%.3f", pr->first.x, pr->first.y, pr->second.x, pr->second.y, *r, mean);
    } else {
      std::fprintf(f.stream(), "%.3f,%.3f,%.3f,%.3f,%.2f", pr->first.x, pr->first.y, pr->second.x, pr->second.y, *r);
    }
    end_line(*pr);
    ++written;
  }
  if (written < readings) {
    std::fprintf(stderr,
                 "commap-world: only %ld of %d readings (%ld pairs drawn, %ld below the %g dBm cutoff): too few free "
                 "pairs hear each other; nothing was written\n",
                 written, readings, drawn, silent, w->params.cutoff_dbm);
    return tools::kExitBadInput;
  }
  // The censored file first: if it cannot be written, neither file is replaced.
  if (!censored_out.empty()) {
    if (Status s = cf.commit(); !s) {
      std::fprintf(stderr, "commap-world: --censored %s; -o %s was not written either\n", s.error().message.c_str(),
                   out.c_str());
      return tools::kExitBadInput;
    }
  }
  if (Status s = f.commit(); !s) {
    std::fprintf(stderr, "commap-world: -o %s%s\n", s.error().message.c_str(),
                 censored_out.empty() ? "" : " (the --censored file was written)");
    return tools::kExitBadInput;
  }
  std::FILE* report = tools::report_stream({out, censored_out});  // not into a CSV on standard output
  if (!censored_out.empty()) {
    std::fprintf(report, "wrote %s: %ld censored readings (polls below the %g dBm cutoff)\n", censored_out.c_str(), silent,
                w->params.cutoff_dbm);
  }
  const char* model = w->realistic ? "realistic signal" : "seed's signal model";
  if (truth == SampleTruth::kPairsOnly) {
    std::fprintf(report, "wrote %s: %ld test pair%s with their true mean, drawn within %g m (%ld below the %g dBm cutoff), %s, seed %llu\n",
                out.c_str(), written, tools::plural(written), w->params.range_m, silent, w->params.cutoff_dbm, model,
                static_cast<unsigned long long>(c.seed));
  } else {
    std::fprintf(report, "wrote %s: %ld reading%s from %ld pair%s drawn within %g m (%ld below the %g dBm cutoff), %s, seed %llu\n",
                out.c_str(), written, tools::plural(written), drawn, tools::plural(drawn), w->params.range_m, silent,
                w->params.cutoff_dbm, model,
                static_cast<unsigned long long>(c.seed));
  }
  return tools::kExitOk;
}

}  // namespace commap::world
