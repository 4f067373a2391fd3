// Google Benchmark of the communication map's loop operations at the sizes (M = 128):
// fit of 5400 and 20000 readings (target <= 1 s and <= 5 s), the warm refit after 100 new readings
// (target <= 60 ms at 5400), the PM utility of 10000 candidate
// pairs (20000 variances, target <= 20 ms), one add (target <= 20 us), the predictions of 10000
// pairs with and without the local correction. Each for the default
// reciprocal kernel (kernel:2) and, side by side, the seed's isotropic one (kernel:0). Run
// pinned to one core:
//   taskset -c 0 build/bench/bench_gp
#include "estimation/eigen_config.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <random>
#include <vector>

#include "estimation/comm_map.hpp"
#include "estimation/simd_kernels.hpp"

namespace {

using namespace commap;
using namespace commap::estimation;

// Readings shaped like a mission in an 80 m x 30 m building: pairs within 50 m, a path-loss
// signal with walls every 10 m and a smooth perturbation, 1 dB noise. `exploring`: the robots
// reach further as the mission goes on (reading i of n within x <= 20 + 60 i / n metres).
std::uint16_t mission_walls(const LocationPair& p) {
  return static_cast<std::uint16_t>(std::abs(std::floor(p.src.x / 10.0) - std::floor(p.dst.x / 10.0)));
}
double mission_signal(const LocationPair& p) {
  const double d = distance(p.src, p.dst);
  return -38.0 - 23.0 * std::log10(std::max(d, 1.0)) - 3.37 * std::min<int>(p.walls, 5) +
         3.0 * std::sin(p.src.x / 7.0) * std::cos(p.dst.y / 5.0);
}
std::vector<Reading> mission_readings(std::size_t n, std::uint64_t seed, bool exploring = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Reading> out;
  while (out.size() < n) {
    const double reach = exploring ? 20.0 + 60.0 * static_cast<double>(out.size()) / static_cast<double>(n) : 80.0;
    Reading r;
    r.pair = {{reach * u01(rng), 30.0 * u01(rng)}, {reach * u01(rng), 30.0 * u01(rng)}, 0};
    if (distance(r.pair.src, r.pair.dst) > 50.0) continue;
    r.pair.walls = mission_walls(r.pair);
    r.rssi_dbm = mission_signal(r.pair) + noise(rng);
    r.robot = static_cast<std::uint16_t>(out.size() % 6);
    r.seq = static_cast<std::uint32_t>(out.size());
    out.push_back(r);
  }
  return out;
}

// kernel: the benchmark's "kernel" argument (a KernelKind value).
std::unique_ptr<CommMap> loaded_map(std::size_t n, std::int64_t kernel) {
  ModelConfig cfg;
  cfg.inducing = 128;
  cfg.mean = MeanKind::kMapAware;
  cfg.kernel = static_cast<KernelKind>(kernel);
  auto map = CommMap::create(cfg);
  for (const auto& r : mission_readings(n, 1)) (void)map->add(r);
  return map;
}

// A fit from scratch (k-means++ seeding, default starting lengthscale) with a generous
// evaluation budget: the figure is the time to convergence.
void BM_FitFromScratch(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::uint32_t evals = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto map = loaded_map(n, state.range(1));
    state.ResumeTiming();
    const FitReport rep = map->fit(EvaluationBudget(100));
    evals = rep.evaluations;
    benchmark::DoNotOptimize(rep.bound);
  }
  state.counters["evaluations"] = evals;
  state.SetLabel(simd::kernels().isa);
}
BENCHMARK(BM_FitFromScratch)->ArgsProduct({{5400, 20000}, {2, 0}})->ArgNames({"n", "kernel"})->Unit(benchmark::kMillisecond)->Iterations(3);

// A fit from scratch under a wall-clock DeadlineBudget of budget_ms (the loop's case), on the
// steady clock: the figure to read is max_ms, the longest fit, against budget_ms. The deadline
// predicts each next pass from the average so far, so a fit may overrun by about one pass
// (about 100 ms at 20000 readings, a gradient pass being dearer than the average).
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
double seconds_since(const void* ctx) {
  const auto* t0 = static_cast<const std::chrono::steady_clock::time_point*>(ctx);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - *t0).count();
}
void BM_FitWithDeadline(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const double budget_s = static_cast<double>(state.range(1)) / 1000.0;
  double max_s = 0.0;
  std::uint32_t evals = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto map = loaded_map(n, 2);
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const FitReport rep = map->fit(DeadlineBudget(seconds_since, &t0, budget_s));
    max_s = std::max(max_s, seconds_since(&t0));
    evals = rep.evaluations;
    benchmark::DoNotOptimize(rep.bound);
  }
  state.counters["budget_ms"] = budget_s * 1000.0;
  state.counters["max_ms"] = max_s * 1000.0;
  state.counters["evaluations"] = evals;
}
BENCHMARK(BM_FitWithDeadline)->ArgsProduct({{5400, 20000}, {100, 250, 500}})->ArgNames({"n", "budget_ms"})
    ->Unit(benchmark::kMillisecond)->Iterations(5);

// A refit of a fitted map with no new readings: FitMode::kAuto then takes the full path (k-means
// warm-started from the previous pairs, the lengthscale search from the previous optimum, the
// inducing-pair steps), the refit every fit was before the warm path.
void BM_FitWarm(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto map = loaded_map(n, state.range(1));
  (void)map->fit(EvaluationBudget(100));
  std::uint32_t evals = 0;
  for (auto _ : state) {
    const FitReport rep = map->fit(EvaluationBudget(100));
    evals = rep.evaluations;
    benchmark::DoNotOptimize(rep.bound);
  }
  state.counters["evaluations"] = evals;
}
BENCHMARK(BM_FitWarm)->ArgsProduct({{5400, 20000}, {2, 0}})->ArgNames({"n", "kernel"})->Unit(benchmark::kMillisecond)->Iterations(3);

// The loop's refit (the firmware's replanning, the simulator's merged map): a map of n - 100
// readings fitted, 100 more readings added, then fit(budget) as the loop calls it. FitMode::kAuto
// takes the warm path (README.md, "Warm refits"): the previous optimum re-solved on the sums that
// add() kept current, then one Adam step (a gradient pass and a bound pass). Target <= 60 ms at
// 5400 readings. Each iteration starts from a freshly fitted map (set-up untimed).
void BM_RefitWarmAfter100(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto extra = mission_readings(100, 5);
  std::uint32_t evals = 0;
  bool warm = false;
  for (auto _ : state) {
    state.PauseTiming();
    auto map = loaded_map(n - extra.size(), state.range(1));
    (void)map->fit(EvaluationBudget(100));
    for (Reading r : extra) {
      r.robot = 7;  // ids unlike the map's own
      (void)map->add(r);
    }
    state.ResumeTiming();
    const FitReport rep = map->fit(EvaluationBudget(100));
    evals = rep.evaluations;
    warm = rep.warm;
    benchmark::DoNotOptimize(rep.bound);
  }
  state.counters["evaluations"] = evals;
  state.counters["warm"] = warm ? 1.0 : 0.0;
}
BENCHMARK(BM_RefitWarmAfter100)->ArgsProduct({{5400, 20000}, {2, 0}})->ArgNames({"n", "kernel"})
    ->Unit(benchmark::kMillisecond)->Iterations(3);

// A mission's refits: 500 readings fitted, then a refit after every 100 more up to 5400 (49
// refits), the robots exploring (mission_readings(..., true)); reciprocal kernel. growth_pct is
// FitOptions::warm_growth in percent: 25 is the default rule, 0 makes every refit full (the
// behaviour before the warm path), 100000 every refit warm. Counters: the refits' mean and
// longest time on the steady clock and in this thread's CPU time (the machine the figures were
// taken on is shared, so the wall clock there also counts other programs on the core), how
// many were warm, and at the end, against a fit from scratch of
// the same 5400 readings (untimed): the bound's difference (nats, positive = the refitted map
// is higher) and the ratio of the RMSEs on 3000 held-out noise-free pairs.
double held_out_rmse(const CommMap& map, const std::vector<Reading>& held) {
  double sum = 0.0;
  for (const Reading& r : held) {
    const double e = map.predict(r.pair).mean_dbm - mission_signal(r.pair);
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(held.size()));
}
void BM_MissionRefits(benchmark::State& state) {
  FitOptions options;
  options.warm_growth = static_cast<double>(state.range(0)) / 100.0;
  const auto data = mission_readings(5400, 1, true);
  const auto held = mission_readings(3000, 99);
  ModelConfig cfg;
  cfg.inducing = 128;
  double mean_ms = 0.0, max_ms = 0.0, mean_cpu_ms = 0.0, max_cpu_ms = 0.0, bound_gap = 0.0, rmse_ratio = 0.0;
  int warm = 0, refits = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto map = CommMap::create(cfg);
    for (std::size_t i = 0; i < 500; ++i) (void)map->add(data[i]);
    (void)map->fit(EvaluationBudget(100));
    state.ResumeTiming();
    double total_s = 0.0, total_cpu_s = 0.0;
    warm = refits = 0;
    max_ms = max_cpu_ms = 0.0;
    for (std::size_t n = 600; n <= data.size(); n += 100) {
      for (std::size_t i = n - 100; i < n; ++i) (void)map->add(data[i]);
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = thread_cpu_seconds();
      const FitReport rep = map->fit(EvaluationBudget(100), options);
      const double s = seconds_since(&t0), c = thread_cpu_seconds() - c0;
      total_s += s;
      total_cpu_s += c;
      max_ms = std::max(max_ms, s * 1000.0);
      max_cpu_ms = std::max(max_cpu_ms, c * 1000.0);
      warm += rep.warm ? 1 : 0;
      ++refits;
    }
    state.PauseTiming();
    mean_ms = total_s * 1000.0 / refits;
    mean_cpu_ms = total_cpu_s * 1000.0 / refits;
    auto cold = CommMap::create(cfg);
    for (const Reading& r : data) (void)cold->add(r);
    const FitReport rc = cold->fit(EvaluationBudget(100));
    bound_gap = map->bound() - rc.bound;
    rmse_ratio = held_out_rmse(*map, held) / held_out_rmse(*cold, held);
    state.ResumeTiming();
  }
  state.counters["refits"] = refits;
  state.counters["warm"] = warm;
  state.counters["mean_ms"] = mean_ms;
  state.counters["max_ms"] = max_ms;
  state.counters["mean_cpu_ms"] = mean_cpu_ms;
  state.counters["max_cpu_ms"] = max_cpu_ms;
  state.counters["bound_gap"] = bound_gap;
  state.counters["rmse_ratio"] = rmse_ratio;
}
BENCHMARK(BM_MissionRefits)->Arg(25)->Arg(0)->Arg(100000)->ArgName("growth_pct")->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// A fit capped at one evaluation, from a fitted map: what the loop pays at least for a refit.
// Not one evaluation alone: it is warm-started k-means (8 Lloyd iterations, O(n M)), one
// evaluation (a data pass, the O(M^3) factorisation and the closed-form inner search), then the
// factorisation again and the posterior (O(M^3)) of the returned state.
void BM_FitCappedAtOneEvaluation(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto map = loaded_map(n, state.range(1));
  (void)map->fit(EvaluationBudget(100));
  for (auto _ : state) benchmark::DoNotOptimize(map->fit(EvaluationBudget(1)).bound);
}
BENCHMARK(BM_FitCappedAtOneEvaluation)->ArgsProduct({{5400, 20000}, {2, 0}})->ArgNames({"n", "kernel"})->Unit(benchmark::kMillisecond);

void BM_PmUtility10000Pairs(benchmark::State& state) {
  auto map = loaded_map(5400, state.range(0));
  (void)map->fit(EvaluationBudget(100));
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> ux(0.0, 80.0), uy(0.0, 30.0);
  std::vector<LocationPair> cand(10000);
  for (auto& c : cand) c = {{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, 1};
  std::vector<double> util(cand.size());
  for (auto _ : state) {
    map->pm_utility(cand, util);
    benchmark::DoNotOptimize(util.data());
  }
  state.SetLabel(simd::kernels().isa);
}
BENCHMARK(BM_PmUtility10000Pairs)->Arg(2)->Arg(0)->ArgName("kernel")->Unit(benchmark::kMillisecond);

// Predictions (mean and latent variance) of 10000 pairs after a fit of 5400 readings: what
// commap-sim's metrics and commap-map predict do. local:1 with the local correction (the default),
// local:0 the sparse map alone.
void BM_Predict10000Pairs(benchmark::State& state) {
  ModelConfig cfg;
  cfg.inducing = 128;
  cfg.mean = MeanKind::kMapAware;
  cfg.local_correction = state.range(0) != 0;
  auto map = CommMap::create(cfg);
  for (const auto& r : mission_readings(5400, 1)) (void)map->add(r);
  (void)map->fit(EvaluationBudget(100));
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> ux(0.0, 80.0), uy(0.0, 30.0);
  std::vector<LocationPair> q(10000);
  for (auto& c : q) c = {{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, 1};
  std::vector<double> mean(q.size()), var(q.size());
  for (auto _ : state) {
    map->predict(q, mean, var);
    benchmark::DoNotOptimize(var.data());
  }
  state.counters["lengthscale_m"] = map->local_correction().hyper().lengthscale;
}
BENCHMARK(BM_Predict10000Pairs)->Arg(1)->Arg(0)->ArgName("local")->Unit(benchmark::kMillisecond);

void BM_AddOneReading(benchmark::State& state) {
  auto map = loaded_map(5400, state.range(0));
  (void)map->fit(EvaluationBudget(100));
  const auto extra = mission_readings(20000, 3);
  std::size_t i = 0;
  for (auto _ : state) {
    Reading r = extra[i % extra.size()];
    r.robot = 7;
    r.seq = static_cast<std::uint32_t>(i++);
    if (map->store().size() >= ReadingStore::kCapacity - 1) {
      state.PauseTiming();
      map = loaded_map(5400, state.range(0));
      (void)map->fit(EvaluationBudget(100));
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(map->add(r));
  }
}
BENCHMARK(BM_AddOneReading)->Arg(2)->Arg(0)->ArgName("kernel")->Unit(benchmark::kMicrosecond);

void BM_RefreshPosterior(benchmark::State& state) {
  auto map = loaded_map(5400, state.range(0));
  (void)map->fit(EvaluationBudget(100));
  for (auto _ : state) benchmark::DoNotOptimize(map->refresh());
}
BENCHMARK(BM_RefreshPosterior)->Arg(2)->Arg(0)->ArgName("kernel")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
