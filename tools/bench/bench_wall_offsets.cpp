// Google Benchmark of the per-wall-piece offsets (estimation/wall_offsets.hpp) on the willow
// map's wall pieces (the most of the four environments): the
// rebuild that a full fit's posterior runs (the pieces' walk of each reading, the 5-fold choice
// of tau^2 and the final solve), the one a warm refit runs (the kept tau^2), the map's warm
// refit with and without the pieces, and the predictions and PM utilities of 10000 pairs with
// and without them.
// Run from the top of the tree (it loads planning/envs/willow.yaml), pinned to one core:
//   taskset -c 0 build/bench/bench_wall_offsets
#include "estimation/eigen_config.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <span>
#include <vector>

#include "estimation/comm_map.hpp"
#include "planning/environments.hpp"
#include "planning/wall_count.hpp"
#include "firmware/readings/wall_piece_lookup.hpp"

namespace {

using namespace commap;
using namespace commap::estimation;

const planning::LoadedMap& willow() {
  static const planning::LoadedMap m = [] {
    auto r = planning::load_environment("willow");
    if (!r.ok()) std::abort();
    return std::move(r).value();
  }();
  return m;
}

// Pairs within 50 m over the map, with wall counts; residual-like signal: N(0, 5^2).
std::vector<Reading> willow_readings(std::size_t n, std::uint64_t seed) {
  const auto& g = willow().grid;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(g.origin().x, g.origin().x + g.width_m()),
      uy(g.origin().y, g.origin().y + g.height_m());
  std::normal_distribution<double> noise(0.0, 5.0);
  std::vector<Reading> out;
  while (out.size() < n) {
    Reading r;
    r.pair = {{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, 0};
    if (distance(r.pair.src, r.pair.dst) > 50.0) continue;
    r.pair.walls = static_cast<std::uint16_t>(planning::grid_wall_count(g, r.pair.src, r.pair.dst));
    r.rssi_dbm = -40.0 - 25.0 * std::log10(std::max(distance(r.pair.src, r.pair.dst), 1.0)) - 5.0 * std::min<int>(r.pair.walls, 5) + noise(rng);
    r.seq = static_cast<std::uint32_t>(out.size());
    out.push_back(r);
  }
  return out;
}

// What both rebuild benchmarks fit: n willow readings and their residual-like signal.
struct Residuals {
  std::vector<Reading> readings;
  std::vector<double> residual;
  explicit Residuals(std::size_t n) : readings(willow_readings(n, 1)) {
    for (const Reading& r : readings) residual.push_back(r.rssi_dbm + 60.0);
  }
};

void BM_WallOffsetsBuild(benchmark::State& state) {
  const firmware::GridWallPieces lookup(willow().grid);
  const Residuals d(static_cast<std::size_t>(state.range(0)));
  auto wo = std::make_unique<WallOffsets>();
  for (auto _ : state) {
    wo->build(d.readings, d.residual.data(), lookup, 25.0, 5);
    benchmark::DoNotOptimize(wo->tau2());
  }
  state.counters["pieces"] = wo->pieces_crossed();
  state.counters["cg_iterations"] = wo->iterations();
}
BENCHMARK(BM_WallOffsetsBuild)->Arg(1000)->Arg(5400)->Arg(20000)->ArgName("n")->Unit(benchmark::kMillisecond);

// A warm refit's rebuild (WallOffsets::Tau2::kKeep): the offsets chosen on n - 100 readings
// (untimed), then rebuilt on n at the kept tau^2, warm-started, only the 100 new segments walked.
void BM_WallOffsetsRebuildKept(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const firmware::GridWallPieces lookup(willow().grid);
  const Residuals d(n);
  const std::span<const Reading> all(d.readings);
  auto wo = std::make_unique<WallOffsets>();
  for (auto _ : state) {
    state.PauseTiming();
    wo->build(all.first(n - 100), d.residual.data(), lookup, 25.0, 5);
    state.ResumeTiming();
    wo->build(all, d.residual.data(), lookup, 25.0, 5, WallOffsets::Tau2::kKeep);
    benchmark::DoNotOptimize(wo->tau2());
  }
  state.counters["walked"] = static_cast<double>(wo->walked());
  state.counters["cg_iterations"] = wo->total_iterations();
  state.counters["tau2"] = wo->tau2();
}
BENCHMARK(BM_WallOffsetsRebuildKept)->Arg(1000)->Arg(5400)->Arg(20000)->ArgName("n")->Unit(benchmark::kMillisecond);

// Willow readings whose walls differ: each piece's own loss (lognormal, median 5 dB, as the
// realistic signal's) instead of the common 5 dB, so the offsets are worth learning.
std::vector<Reading> willow_piece_readings(std::size_t n, std::uint64_t seed, const firmware::GridWallPieces& lookup) {
  std::mt19937_64 rng(seed + 1000);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> loss(WallOffsets::kMaxPieces);
  for (double& l : loss) l = 5.0 * std::exp(0.45 * g(rng));
  auto rs = willow_readings(n, seed);
  for (Reading& r : rs) {
    std::uint16_t buf[5];
    const int k = lookup.crossed(r.pair, buf);
    for (int j = 0; j < k; ++j)
      if (buf[j] < WallOffsets::kMaxPieces) r.rssi_dbm -= loss[buf[j]] - 5.0;
  }
  return rs;
}

// The map's warm refit after 100 more readings (bench_gp's BM_RefitWarmAfter100, its target
// 60 ms at 5400 readings) with the willow wall pieces attached (pieces:1) and without (0): n -
// 100 readings fitted from scratch (untimed), 100 added, the timed fit takes the warm path and
// rebuilds the posterior, the offsets and the local correction.
void BM_RefitWarmAfter100Willow(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const firmware::GridWallPieces lookup(willow().grid);
  const auto rs = willow_piece_readings(n, 1, lookup);
  bool warm = false, offsets = false;
  for (auto _ : state) {
    state.PauseTiming();
    ModelConfig cfg;
    cfg.inducing = 128;
    auto map = CommMap::create(cfg);
    if (state.range(1) != 0) map->set_wall_pieces(&lookup);
    for (std::size_t i = 0; i + 100 < n; ++i) (void)map->add(rs[i]);
    (void)map->fit(EvaluationBudget(100));
    for (std::size_t i = n - 100; i < n; ++i) (void)map->add(rs[i]);
    state.ResumeTiming();
    const FitReport rep = map->fit(EvaluationBudget(100));
    warm = rep.warm;
    offsets = map->wall_offsets().ready();
    benchmark::DoNotOptimize(rep.bound);
    state.PauseTiming();
    map->set_wall_pieces(nullptr);
    map.reset();
    state.ResumeTiming();
  }
  state.counters["warm"] = warm ? 1.0 : 0.0;
  state.counters["offsets"] = offsets ? 1.0 : 0.0;
}
BENCHMARK(BM_RefitWarmAfter100Willow)->ArgsProduct({{5400}, {1, 0}})->ArgNames({"n", "pieces"})
    ->Unit(benchmark::kMillisecond)->Iterations(3);

// Predictions of 10000 pairs after a fit of 5400 readings (local correction on): pieces:1 with
// the wall pieces, pieces:0 without (the map of bench_gp's BM_Predict10000Pairs).
void BM_Predict10000PairsWillow(benchmark::State& state) {
  ModelConfig cfg;
  cfg.inducing = 128;
  auto map = CommMap::create(cfg);
  for (const auto& r : willow_readings(5400, 1)) (void)map->add(r);
  const firmware::GridWallPieces lookup(willow().grid);
  if (state.range(0) != 0) map->set_wall_pieces(&lookup);
  (void)map->fit(EvaluationBudget(60));
  const auto q_readings = willow_readings(10000, 2);
  std::vector<LocationPair> q;
  for (const auto& r : q_readings) q.push_back(r.pair);
  std::vector<double> mean(q.size()), var(q.size());
  for (auto _ : state) {
    map->predict(q, mean, var);
    benchmark::DoNotOptimize(var.data());
  }
  map->set_wall_pieces(nullptr);
}
BENCHMARK(BM_Predict10000PairsWillow)->Arg(1)->Arg(0)->ArgName("pieces")->Unit(benchmark::kMillisecond);

// The PM utility of 10000 candidate pairs after a fit of 5400 readings whose walls differ:
// pieces:1 with the wall pieces (the offsets' variance added: a walk of each pair's segment),
// pieces:0 without (bench_gp's BM_PmUtility10000Pairs on these readings).
void BM_PmUtility10000PairsWillow(benchmark::State& state) {
  ModelConfig cfg;
  cfg.inducing = 128;
  auto map = CommMap::create(cfg);
  const firmware::GridWallPieces lookup(willow().grid);
  for (const auto& r : willow_piece_readings(5400, 1, lookup)) (void)map->add(r);
  if (state.range(0) != 0) map->set_wall_pieces(&lookup);
  (void)map->fit(EvaluationBudget(60));
  const auto q_readings = willow_readings(10000, 2);
  std::vector<LocationPair> q;
  for (const auto& r : q_readings) q.push_back(r.pair);
  std::vector<double> util(q.size());
  for (auto _ : state) {
    map->pm_utility(q, util);
    benchmark::DoNotOptimize(util.data());
  }
  state.counters["offsets"] = map->wall_offsets().ready() ? 1.0 : 0.0;
  map->set_wall_pieces(nullptr);
}
BENCHMARK(BM_PmUtility10000PairsWillow)->Arg(1)->Arg(0)->ArgName("pieces")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
