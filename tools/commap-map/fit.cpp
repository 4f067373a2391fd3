// commap-map fit: readings CSV -> fitted .cmap (k-means inducing pairs, bounded hyperparameter
// search under --budget-ms on the wall clock).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>

#include "tools/commap-map/map_tool.hpp"
#include "tools/lib/cli.hpp"

namespace commap::map_tool {

namespace {
struct Stopwatch {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  static double elapsed(const void* self) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - static_cast<const Stopwatch*>(self)->start).count();
  }
};
}  // namespace

int run_fit(const std::string& data, const std::string& mean_name, const std::string& kernel, const std::string& env_name,
            int inducing, int inducing_steps, int budget_ms, bool no_readings, const std::string& out,
            const std::string& censored) {
  using namespace estimation;
  using namespace commap::tools;
  ModelConfig cfg;  // cfg.mean is the library's default (see estimation/README.md)
  if (!mean_name.empty()) {
    const auto m = parse_mean(mean_name);
    if (!m) { std::fprintf(stderr, "commap-map: --mean: expected constant, pathloss or map, got '%s'\n", mean_name.c_str()); return 2; }
    cfg.mean = *m;
  }
  if (cfg.mean == MeanKind::kMapAware && env_name.empty()) {
    if (!mean_name.empty()) { std::fprintf(stderr, "commap-map: --mean map needs --env (the walls come from the map)\n"); return 2; }
    std::fprintf(stderr, "commap-map: note: no --env, so the default map-aware mean falls back to the path-loss mean\n");
    cfg.mean = MeanKind::kPathLoss;
  }
  cfg.kernel = kernel == "ard" ? KernelKind::kArd : (kernel == "reciprocal" ? KernelKind::kReciprocal : KernelKind::kIsotropic);
  cfg.inducing = inducing;
  cfg.inducing_steps = inducing_steps;
  std::optional<Env> env;
  if (!env_name.empty()) {
    auto loaded = load_env(env_name);
    if (!loaded) {
      std::fprintf(stderr, "commap-map: %s\n", loaded.error().message.c_str());
      return tools::exit_status(loaded.error());
    }
    env = std::move(loaded).value();
  }
  if (!censored.empty()) {
    std::error_code e1, e2;
    if (censored == data || std::filesystem::equivalent(censored, data, e1)) {
      std::fprintf(stderr, "commap-map: --censored %s is also --data: a reading cannot be its own censored reading\n",
                   censored.c_str());
      return tools::kExitUsage;
    }
    if (no_readings) {
      std::fprintf(stderr, "commap-map: --no-readings would drop the censored readings (the map file's posterior is "
                           "rebuilt from them on load); leave out one of the two\n");
      return tools::kExitUsage;
    }
  }
  if (output_is_an_input(out, {data}, env ? &*env : nullptr) ||
      (!censored.empty() && output_is_an_input(out, {censored}, nullptr)))
    return tools::kExitBadInput;
  auto csv = read_csv(data, CsvKind::kReadings);
  if (!csv) return 1;
  std::optional<CsvParse> ccsv;
  if (!censored.empty()) {
    auto c = read_csv(censored, CsvKind::kReadings);
    if (!c) return 1;
    if (c->rows.size() > ReadingStore::kCensoredCapacity) {
      std::fprintf(stderr, "commap-map: %s: %zu censored readings, more than the map's capacity of %zu\n", censored.c_str(),
                   c->rows.size(), ReadingStore::kCensoredCapacity);
      return 1;
    }
    ccsv = std::move(c);
  }
  if (csv->rows.empty()) { std::fprintf(stderr, "commap-map: %s: no readings\n", data.c_str()); return 1; }
  if (csv->rows.size() > ReadingStore::kCapacity) {
    std::fprintf(stderr, "commap-map: %s: %zu readings, more than the map's capacity of %zu\n", data.c_str(), csv->rows.size(),
                 ReadingStore::kCapacity);
    return 1;
  }
  if (env) {
    if (!check_bounds(data, csv->rows, env->bounds)) return 1;
    count_walls(*env, csv->rows);
    if (ccsv) {
      if (!check_bounds(censored, ccsv->rows, env->bounds)) return 1;
      count_walls(*env, ccsv->rows);
    }
  }
  // The wall pieces are declared before the map, so destroyed after it (it keeps a pointer).
  std::unique_ptr<firmware::GridWallPieces> pieces;
  auto map = CommMap::create(cfg);
  if (env) pieces = attach_wall_pieces(*env, *map);
  std::map<std::uint64_t, std::size_t> first_line;  // only to name the earlier line of a repeated id
  std::size_t repeats = 0;
  for (std::size_t i = 0; i < csv->rows.size(); ++i) {
    const CsvRow& row = csv->rows[i];
    Reading r;
    r.pair = row.pair;
    r.rssi_dbm = row.rssi_dbm;
    r.robot = row.has_id ? row.robot : 0;
    r.seq = row.has_id ? row.seq : static_cast<std::uint32_t>(i);
    const auto res = map->add(r);
    if (res == ReadingStore::AddResult::kDuplicate) {
      if (++repeats <= 20)
        std::fprintf(stderr, "commap-map: %s: line %zu: reading (robot %u, seq %u) repeats line %zu\n", data.c_str(), row.line,
                     r.robot, r.seq, first_line[reading_key(r.robot, r.seq)]);
    } else if (res != ReadingStore::AddResult::kAdded) {
      std::fprintf(stderr, "commap-map: %s: line %zu: reading refused\n", data.c_str(), row.line);
      return 1;
    } else {
      first_line[reading_key(r.robot, r.seq)] = row.line;
    }
  }
  if (repeats > 0) {
    std::fprintf(stderr, "commap-map: %s: %zu repeated reading id%s; nothing was used\n", data.c_str(), repeats,
                 tools::plural(static_cast<long long>(repeats)));
    return 1;
  }
  // The censored readings: ids from their robot/seq columns, else robot 0 numbered after the
  // readings, so the two files' default ids never collide.
  if (ccsv) {
    for (std::size_t i = 0; i < ccsv->rows.size(); ++i) {
      const CsvRow& row = ccsv->rows[i];
      Reading r;
      r.pair = row.pair;
      r.rssi_dbm = row.rssi_dbm;
      r.censored = true;
      r.robot = row.has_id ? row.robot : 0;
      r.seq = row.has_id ? row.seq : static_cast<std::uint32_t>(csv->rows.size() + i);
      const auto res = map->add(r);
      if (res == ReadingStore::AddResult::kDuplicate) {
        std::fprintf(stderr, "commap-map: %s: line %zu: censored reading (robot %u, seq %u) repeats an id of a reading\n",
                     censored.c_str(), row.line, r.robot, r.seq);
        return 1;
      }
      if (res != ReadingStore::AddResult::kAdded) {
        std::fprintf(stderr, "commap-map: %s: line %zu: censored reading refused\n", censored.c_str(), row.line);
        return 1;
      }
    }
  }
  Stopwatch sw;
  const DeadlineBudget budget(&Stopwatch::elapsed, &sw, budget_ms / 1000.0);
  const FitReport rep = map->fit(budget);
  const double ms = Stopwatch::elapsed(&sw) * 1000.0;
  if (!rep.fitted) {
    // What the data looked like, so the user has a cause to look at (readings all at one level
    // leave no variance to fit; a handful leave too little), not only a count.
    double lo = 0.0, hi = 0.0;
    for (std::size_t i = 0; i < csv->rows.size(); ++i) {
      const double v = csv->rows[i].rssi_dbm;
      lo = i == 0 ? v : std::min(lo, v);
      hi = i == 0 ? v : std::max(hi, v);
    }
    std::fprintf(stderr,
                 "commap-map: %s: fit failed (%u numeric failures in %u bound evaluations); the %zu readings' rssi_dbm "
                 "spans %g..%g dBm%s\n",
                 data.c_str(), map->numeric_failures(), rep.evaluations, csv->rows.size(), lo, hi,
                 hi - lo < 1.0 ? " (nearly one level: nothing for the kernel to fit)" : "");
    return 1;
  }
  MapMeta meta;
  meta.fit_time_ms = ms;
  if (env) {
    meta.env = env_name;
    meta.has_bounds = true;
    for (int k = 0; k < 4; ++k) meta.bounds[k] = env->bounds[k];
  }
  if (const Status s = save_map_file(out, *map, meta, !no_readings); !s) {
    std::fprintf(stderr, "commap-map: %s\n", s.error().message.c_str());
    return 1;
  }
  const auto& h = map->hyper();
  std::FILE* report = tools::report_stream({out});  // not into a .cmap written to standard output
  std::fprintf(report, "fitted %zu reading%s, %d inducing pair%s, %s mean, %s kernel, in %.0f ms (%u evaluation%s, budget %d ms)\n",
              rep.readings, rep.readings == 1 ? "" : "s", rep.inducing, rep.inducing == 1 ? "" : "s", to_string(cfg.mean),
              to_string(cfg.kernel), ms, rep.evaluations, rep.evaluations == 1 ? "" : "s", budget_ms);
  if (map->store().censored_size() > 0)
    std::fprintf(report, "censored readings: %zu, in the posterior through EP sites (%u sweeps)\n", map->store().censored_size(),
                map->ep_sweeps());
  std::fprintf(report, "lengthscale %.2f/%.2f m, signal sd %.2f dB, noise sd %.2f dB, mean beta %.2f %.3f %.3f, bound %.1f\n",
              h.lengthscale[0], h.lengthscale[1], std::sqrt(h.signal_var), std::sqrt(h.noise_var), h.beta[0], h.beta[1], h.beta[2],
              rep.bound);
  if (const WallOffsets& wo = map->wall_offsets(); wo.ready())
    std::fprintf(report, "wall pieces: %d crossed by the readings, offset prior sd %.2f dB (cross-validated), %d CG iterations\n", wo.pieces_crossed(),
                std::sqrt(wo.tau2()), wo.iterations());
  else if (pieces)
    std::fprintf(report, "wall pieces: no offsets (none beat the common wall loss out of fold)\n");
  std::fprintf(report, "wrote %s\n", out.c_str());
  return 0;
}

}  // namespace commap::map_tool
