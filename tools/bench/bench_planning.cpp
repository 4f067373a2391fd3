// Benchmarks of the PM planner's parts: building the travel table once per map (office,
// cluttered), its lookups, and PmPlanner::plan with 10000 candidates and 40 joint waypoints
// with a cheap utility (the GP's cost excluded; target well under 50 ms on office), backups.
// RM's min-max path assignment (MinMaxAssigner::solve): 10 waypoints x 3 followers (target:
// proven optimal in <= 50 ms) and 12 x 5 (the seed's largest), on random Euclidean instances.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "planning/environments.hpp"
#include "planning/minmax_assignment.hpp"
#include "planning/pm_planner.hpp"

namespace {

using commap::SplitMix64;
using commap::Vec2;
using namespace commap::planning;

struct World {
  explicit World(const char* name) {
    auto env = load_environment(name);
    if (!env.ok()) return;
    grid = env.value().grid;
    free_space = std::make_unique<FreeSpace>(grid);
    auto t = TravelTable::build(*free_space);
    if (!t.ok()) return;
    travel = std::move(t.value());
    planner = std::make_unique<PmPlanner>(grid, *free_space, *travel);
    SplitMix64 rng(42);
    for (int i = 0; i < 4096; ++i) points.push_back(*free_space->sample(rng, 0));
    // 40 joint waypoints: two other pairs' paths across the map, 20 positions each.
    const Vec2 l1[] = {points[0], points[1]}, f1[] = {points[2], points[3]};
    const Vec2 l2[] = {points[4], points[5]}, f2[] = {points[6], points[7]};
    JointWaypoint buf[20];
    for (const auto& [l, f] : {std::pair{std::span<const Vec2>(l1), std::span<const Vec2>(f1)},
                               std::pair{std::span<const Vec2>(l2), std::span<const Vec2>(f2)}}) {
      const std::size_t n = extrapolate_joint(l, f, 0.1, buf);  // widened to fit the 20
      joint.insert(joint.end(), buf, buf + n);
    }
    for (std::size_t i = 8; i + 1 < points.size(); i += 2) {
      const double d = TravelTable::straight(points[i], points[i + 1]);
      if (d > 40.0 && d < 50.0) {
        far_a = points[i];
        far_b = points[i + 1];
        break;
      }
    }
  }
  bool ok() const { return planner != nullptr; }
  OccupancyGrid grid;
  std::unique_ptr<FreeSpace> free_space;
  std::unique_ptr<TravelTable> travel;
  std::unique_ptr<PmPlanner> planner;
  std::vector<Vec2> points;
  std::vector<JointWaypoint> joint;
  Vec2 far_a, far_b;  // 40..50 m apart
};

World& office() {
  static World w("office");
  return w;
}
World& cluttered() {
  static World w("cluttered");
  return w;
}

void build(benchmark::State& state, World& w) {
  if (!w.ok()) {
    state.SkipWithError("the environment did not load");
    return;
  }
  std::size_t cells = 0, bytes = 0, total = 0;
  for (auto _ : state) {
    auto t = TravelTable::build(*w.free_space);
    cells = t.value()->cells();
    bytes = t.value()->bytes();
    total = t.value()->total_bytes();
    benchmark::DoNotOptimize(cells);
  }
  state.counters["nodes"] = static_cast<double>(cells);
  state.counters["table_MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["total_MB"] = static_cast<double>(total) / 1e6;
}
void BM_TravelTableBuildOffice(benchmark::State& state) { build(state, office()); }
BENCHMARK(BM_TravelTableBuildOffice)->Unit(benchmark::kMillisecond)->Iterations(3);
void BM_TravelTableBuildCluttered(benchmark::State& state) { build(state, cluttered()); }
BENCHMARK(BM_TravelTableBuildCluttered)->Unit(benchmark::kMillisecond)->Iterations(3);

// Random pairs over the whole map (the table is 6 MB: mostly cache misses).
void BM_TravelDistanceOffice(benchmark::State& state) {
  World& w = office();
  std::size_t i = 0;
  for (auto _ : state) {
    const double d = w.travel->distance(w.points[i & 4095], w.points[(i * 7 + 1) & 4095]);
    benchmark::DoNotOptimize(d);
    ++i;
  }
}
BENCHMARK(BM_TravelDistanceOffice);

// Both places resolved once (as plan() does for joint waypoints): the table read alone.
void BM_TravelDistancePlacesOffice(benchmark::State& state) {
  World& w = office();
  std::vector<TravelTable::Place> places;
  for (const Vec2 p : w.points) places.push_back(w.travel->locate(p));
  std::size_t i = 0;
  for (auto _ : state) {
    const double d = w.travel->distance(places[i & 4095], places[(i * 7 + 1) & 4095]);
    benchmark::DoNotOptimize(d);
    ++i;
  }
}
BENCHMARK(BM_TravelDistancePlacesOffice);

// A utility as cheap as it gets, so the figure is the planner's own cost.
void cheap_utility(void*, std::span<const PairCandidate> c, std::span<double> u) {
  for (std::size_t i = 0; i < c.size(); ++i) u[i] = c[i].a.x + c[i].b.y + 0.1 * c[i].walls;
}

void plan(benchmark::State& state, World& w, double d_min) {
  if (!w.ok()) {
    state.SkipWithError("the environment did not load");
    return;
  }
  PmPlanInput in{w.points[100], w.points[101], w.joint, 50.0, d_min, 10000};
  SplitMix64 rng(7);
  PmPlan p;
  for (auto _ : state) {
    p = w.planner->plan(in, rng, cheap_utility, nullptr);
    benchmark::DoNotOptimize(p.utility);
  }
  state.counters["joint"] = static_cast<double>(w.joint.size());
  state.counters["sampled"] = p.sampled;
  state.counters["pruned"] = p.pruned;
  state.counters["scored"] = p.scored;
}
// d_min 20 m, the seed's: most candidates near the other pairs' paths are pruned.
void BM_PmPlanOffice10k(benchmark::State& state) { plan(state, office(), 20.0); }
BENCHMARK(BM_PmPlanOffice10k)->Unit(benchmark::kMillisecond);
// d_min 5 m: few pruned, so nearly every candidate pays for its wall count.
void BM_PmPlanOffice10kFewPruned(benchmark::State& state) { plan(state, office(), 5.0); }
BENCHMARK(BM_PmPlanOffice10kFewPruned)->Unit(benchmark::kMillisecond);
void BM_PmPlanCluttered10k(benchmark::State& state) { plan(state, cluttered(), 20.0); }
BENCHMARK(BM_PmPlanCluttered10k)->Unit(benchmark::kMillisecond);

// Backups for targets 40..50 m apart (range 50 m: far from a guaranteed link).
void BM_BackupsOffice(benchmark::State& state) {
  World& w = office();
  SplitMix64 rng(3);
  Vec2 bl, bf;
  for (auto _ : state) {
    w.planner->backups(w.far_a, w.far_b, 50.0, rng, bl, bf);
    benchmark::DoNotOptimize(bl);
  }
}
BENCHMARK(BM_BackupsOffice)->Unit(benchmark::kMicrosecond);

// Waypoints and starts uniform in a 40 m square (a region and its surroundings), Euclidean
// distances; a fixed seed per size, so every run solves the same instances.
void assignment(benchmark::State& state, std::size_t followers, std::size_t waypoints) {
  const std::size_t n = followers + waypoints;
  constexpr int kInstances = 8;  // cycled, so one lucky instance does not make the figure
  std::vector<std::vector<double>> d(kInstances, std::vector<double>(n * n));
  SplitMix64 rng(1000 + 10 * followers + waypoints);
  for (auto& m : d) {
    std::vector<Vec2> p(n);
    for (Vec2& q : p) q = {40.0 * rng.uniform(), 40.0 * rng.uniform()};
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) m[i * n + j] = TravelTable::straight(p[i], p[j]);
  }
  MinMaxAssigner solver;
  MinMaxAssignment r;
  std::size_t i = 0, proven = 0, runs = 0;
  double gap = 0.0;
  for (auto _ : state) {
    r = solver.solve(d[i++ % kInstances], followers, waypoints);
    // The whole result, not r.max_travel: benchmark 1.7's DoNotOptimize on a double lvalue
    // ("+m,r") can hand back garbage under GCC.
    benchmark::DoNotOptimize(r);
    proven += r.proven_optimal ? 1 : 0;
    gap += r.greedy_max_travel / r.max_travel - 1.0;
    ++runs;
  }
  state.counters["work"] = static_cast<double>(r.work);
  state.counters["proven"] = static_cast<double>(proven) / static_cast<double>(runs);
  // How far the greedy start (the answer when the budget ends at once) is above the optimum.
  state.counters["greedy_gap"] = gap / static_cast<double>(runs);
}
void BM_MinMaxAssign10x3(benchmark::State& state) { assignment(state, 3, 10); }
BENCHMARK(BM_MinMaxAssign10x3)->Unit(benchmark::kMillisecond);
void BM_MinMaxAssign12x5(benchmark::State& state) { assignment(state, 5, 12); }
BENCHMARK(BM_MinMaxAssign12x5)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
