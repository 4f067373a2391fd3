// Benchmarks of the RM planner (RmPlanner::plan, seed 000 Algorithm 2) on office with a cheap
// utility (the GP's cost excluded, as for PM's benchmark): 100 regions, the seed's RM-2 and RM-3
// settings (1 follower with 2 waypoints, 2 followers with 2), and the largest (5 followers,
// 12 waypoints, d_min 5 m), with another leader's centre to keep away from.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "planning/environments.hpp"
#include "planning/rm_planner.hpp"

namespace {

using commap::SplitMix64;
using commap::Vec2;
using namespace commap::planning;

struct World {
  World() {
    auto env = load_environment("office");
    if (!env.ok()) return;
    grid = env.value().grid;
    free_space = std::make_unique<FreeSpace>(grid);
    auto t = TravelTable::build(*free_space);
    if (!t.ok()) return;
    travel = std::move(t.value());
    pm = std::make_unique<PmPlanner>(grid, *free_space, *travel);
    rm = std::make_unique<RmPlanner>(grid, *free_space, *travel, *pm);
    SplitMix64 rng(42);
    for (int i = 0; i < 8; ++i) points.push_back(*free_space->sample(rng, 0));
  }
  OccupancyGrid grid;
  std::unique_ptr<FreeSpace> free_space;
  std::unique_ptr<TravelTable> travel;
  std::unique_ptr<PmPlanner> pm;
  std::unique_ptr<RmPlanner> rm;
  std::vector<Vec2> points;
};

World& office() {
  static World w;
  return w;
}

// Larger towards one corner: cheap, and it gives the regions and the grid a clear order.
void corner(void*, std::span<const PairCandidate> c, std::span<double> u) {
  for (std::size_t i = 0; i < c.size(); ++i) u[i] = c[i].a.x + c[i].a.y + 0.5 * (c[i].b.x + c[i].b.y);
}

void plan(benchmark::State& state, std::size_t followers, int waypoints, double d_min) {
  World& w = office();
  if (w.rm == nullptr) {
    state.SkipWithError("office did not load");
    return;
  }
  const std::vector<Vec2> fs(w.points.begin() + 1, w.points.begin() + 1 + static_cast<long>(followers));
  const std::vector<Vec2> others{w.points[7]};
  RmPlanInput in;
  in.leader = w.points[0];
  in.followers = fs;
  in.other_centres = others;
  in.range_m = 50.0;
  in.d_min_m = d_min;
  in.regions = 100;
  in.waypoints = waypoints;
  SplitMix64 rng(7);
  int found = 0;
  for (auto _ : state) {
    const RmPlan p = w.rm->plan(in, rng, corner, nullptr);
    found += p.found() ? 1 : 0;
    benchmark::DoNotOptimize(&p);
  }
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(state.iterations());
}

void BM_RmPlanOfficeRm2(benchmark::State& state) { plan(state, 1, 2, 20.0); }
BENCHMARK(BM_RmPlanOfficeRm2)->Unit(benchmark::kMillisecond);
void BM_RmPlanOfficeRm3(benchmark::State& state) { plan(state, 2, 2, 15.0); }
BENCHMARK(BM_RmPlanOfficeRm3)->Unit(benchmark::kMillisecond);
void BM_RmPlanOffice5x12(benchmark::State& state) { plan(state, 5, 12, 5.0); }
BENCHMARK(BM_RmPlanOffice5x12)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
