// Benchmarks of the geometry queries planners and the signal simulation make (budget: 10000 line
// of sight plus wall-count queries between random free pairs within 50 m on the office map in
// <= 20 ms on one core), FCL and the grid side by side. One iteration = all 10000 pairs.
#include <benchmark/benchmark.h>

#include <random>
#include <utility>
#include <vector>

#include "hal/fake/env_generators.hpp"
#include "planning/environments.hpp"
#include "planning/free_space.hpp"
#include "planning/geometry.hpp"
#include "planning/wall_count.hpp"

namespace {

using commap::Vec2;
using namespace commap::planning;
using commap::hal::fake::generate_cluttered;
using commap::hal::fake::generate_office;

struct Scene {
  explicit Scene(OccupancyGrid g) : grid(std::move(g)) {
    const FreeSpace fs(grid);
    std::mt19937_64 rng(7);
    while (pairs.size() < 10000) {
      const Vec2 a = *fs.sample(rng, 0), b = *fs.sample(rng, 0);
      if (distance(a, b) <= 50.0) pairs.emplace_back(a, b);
    }
  }
  OccupancyGrid grid;
  std::vector<std::pair<Vec2, Vec2>> pairs;
};

const Scene& office() {
  static const Scene s(generate_office());
  return s;
}
const Scene& cluttered() {
  static const Scene s(generate_cluttered());
  return s;
}
const Scene& scene(int which) { return which == 0 ? office() : cluttered(); }

// Grid: sight and walls from one traversal.
void BM_GridCrossing10k(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    int sum = 0;
    for (const auto& [a, b] : s.pairs) {
      const SegmentCrossing c = grid_segment_crossing(s.grid, a, b);
      sum += c.walls + c.line_of_sight;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel(state.range(0) == 0 ? "office" : "cluttered");
}
BENCHMARK(BM_GridCrossing10k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Grid: the two queries as separate calls (sight stops at the first obstacle).
void BM_GridSightThenWalls10k(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    int sum = 0;
    for (const auto& [a, b] : s.pairs) sum += grid_line_of_sight(s.grid, a, b) + grid_wall_count(s.grid, a, b);
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel(state.range(0) == 0 ? "office" : "cluttered");
}
BENCHMARK(BM_GridSightThenWalls10k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// FCL, the default: the segment walked through FCL's AABB tree of merged boxes.
void BM_FclRayCrossing10k(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  const Geometry geo(s.grid);
  for (auto _ : state) {
    int sum = 0;
    for (const auto& [a, b] : s.pairs) {
      const SegmentCrossing c = geo.segment_crossing(a, b);
      sum += c.walls + c.line_of_sight;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel(std::string(state.range(0) == 0 ? "office" : "cluttered") + ", " +
                 std::to_string(geo.rects().size()) + " boxes");
}
BENCHMARK(BM_FclRayCrossing10k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// FCL's broadphase collide() with each piece's box; second argument: piece length in dm
// (1000 = the whole segment's box).
void BM_FclBroadphaseCrossing10k(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  GeometryOptions options;
  options.segments = GeometryOptions::Segments::kBroadphaseChunks;
  options.chunk_length_m = static_cast<double>(state.range(1)) / 10.0;
  const Geometry geo(s.grid, options);
  for (auto _ : state) {
    int sum = 0;
    for (const auto& [a, b] : s.pairs) {
      const SegmentCrossing c = geo.segment_crossing(a, b);
      sum += c.walls + c.line_of_sight;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel(std::string(state.range(0) == 0 ? "office" : "cluttered") + ", " +
                 std::to_string(geo.rects().size()) + " boxes");
}
BENCHMARK(BM_FclBroadphaseCrossing10k)
    ->Args({0, 10})->Args({0, 20})->Args({0, 50})->Args({0, 1000})
    ->Args({1, 10})->Args({1, 20})->Args({1, 1000})
    ->Unit(benchmark::kMillisecond);

void BM_FclSightThenWalls10k(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  const Geometry geo(s.grid);
  for (auto _ : state) {
    int sum = 0;
    for (const auto& [a, b] : s.pairs) sum += geo.line_of_sight(a, b) + geo.wall_count(a, b);
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel(state.range(0) == 0 ? "office" : "cluttered");
}
BENCHMARK(BM_FclSightThenWalls10k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Clearance and footprint checks at 10000 free points.
void BM_FclClearance10k(benchmark::State& state) {
  const Scene& s = office();
  const Geometry geo(s.grid);
  for (auto _ : state) {
    double sum = 0;
    for (const auto& [a, b] : s.pairs) sum += geo.clearance(a) + geo.footprint_free(b);
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_FclClearance10k)->Unit(benchmark::kMillisecond);

// Building the FCL geometry (once per map).
void BM_FclBuild(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    Geometry geo(s.grid);
    benchmark::DoNotOptimize(&geo);
  }
}
BENCHMARK(BM_FclBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
