// Benchmarks of the travel-distance field (budget: one field over an 80 m x 30 m map at 0.1 m,
// 240k cells, in <= 20 ms on one core), path extraction, and building the free space (once per
// map). The office-like grid is made here: rooms off two corridors, 0.2 m walls, 1 m doors.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

#include "planning/distance_field.hpp"
#include "planning/map_loader.hpp"

namespace {

using commap::Vec2;
using namespace commap::planning;

OccupancyGrid office_grid() {
  constexpr int kW = 800, kH = 300;  // 80 m x 30 m at 0.1 m
  OccupancyGrid g(kW, kH, 0.1, {0.0, 0.0}, Cell::kFree);
  auto wall = [&](int c0, int r0, int c1, int r1) {  // inclusive rectangle
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) g.set({c, r}, Cell::kOccupied);
  };
  auto door = [&](int c0, int r0, int c1, int r1) {
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) g.set({c, r}, Cell::kFree);
  };
  wall(0, 0, kW - 1, 1);
  wall(0, kH - 2, kW - 1, kH - 1);
  wall(0, 0, 1, kH - 1);
  wall(kW - 2, 0, kW - 1, kH - 1);
  // Two corridors 2 m wide at y = 9..11 m and 19..21 m; rooms of 5 m x 8 m (bottom, top) and
  // 5 m x 7 m (middle) between and beside them, each with a 1 m door onto a corridor.
  const int corridors[2][2] = {{90, 110}, {190, 210}};
  for (const auto& c : corridors) {
    wall(2, c[0] - 2, kW - 3, c[0] - 1);
    wall(2, c[1], kW - 3, c[1] + 1);
  }
  for (int x = 50; x < kW - 2; x += 50) {
    wall(x, 2, x + 1, 87);
    wall(x, 112, x + 1, 187);
    wall(x, 212, x + 1, kH - 3);
  }
  for (int x = 2; x + 40 < kW; x += 50) {
    door(x + 20, 88, x + 29, 89);     // bottom rooms onto corridor 1
    door(x + 20, 110, x + 29, 111);   // middle rooms onto corridor 1
    door(x + 30, 188, x + 39, 189);   // middle rooms onto corridor 2 as well
    door(x + 20, 210, x + 29, 211);   // top rooms onto corridor 2
  }
  // Some furniture: desks in every bottom room.
  for (int x = 10; x + 40 < kW; x += 50) wall(x, 30, x + 15, 40);
  return g;
}

struct World {
  explicit World(const OccupancyGrid& g)
      : grid(g), free_space(grid), field(free_space), field8(free_space, Connectivity::k8) {
    std::mt19937_64 rng(42);
    for (int i = 0; i < 64; ++i) points.push_back(*free_space.sample(rng, 0));
  }
  OccupancyGrid grid;
  FreeSpace free_space;
  DistanceField field;   // 16-connected, the default
  DistanceField field8;  // 8-connected
  std::vector<Vec2> points;
};

World& office() {
  static World w(office_grid());
  return w;
}

std::unique_ptr<World> real_map(const char* yaml) {
  auto m = load_map(yaml);
  return m.ok() ? std::make_unique<World>(m.value().grid) : nullptr;
}
World* willow() {
  static std::unique_ptr<World> w = real_map("../shared/maps/willow-full.yaml");
  return w.get();
}
World* grass() {
  static std::unique_ptr<World> w = real_map("../shared/maps/grass.yaml");
  return w.get();
}

void run_fields(benchmark::State& state, World& w, DistanceField& field) {
  std::size_t i = 0;
  for (auto _ : state) {
    const bool ok = field.compute(w.points[i++ % w.points.size()]);
    benchmark::DoNotOptimize(ok);
  }
  state.counters["cells"] = static_cast<double>(w.grid.width()) * w.grid.height();
  state.counters["free_cells"] = static_cast<double>(w.free_space.free_cells());
  state.counters["reached"] = static_cast<double>(field.reached_cells());
}
void run_fields(benchmark::State& state, World& w) { run_fields(state, w, w.field); }

void BM_FieldOffice800x300(benchmark::State& state) { run_fields(state, office()); }
BENCHMARK(BM_FieldOffice800x300)->Unit(benchmark::kMillisecond);

void BM_Field8Office800x300(benchmark::State& state) { run_fields(state, office(), office().field8); }
BENCHMARK(BM_Field8Office800x300)->Unit(benchmark::kMillisecond);

void BM_FieldWillow584x526(benchmark::State& state) {
  World* w = willow();
  if (w == nullptr) {
    state.SkipWithError("../shared/maps/willow-full.yaml is absent");
    return;
  }
  run_fields(state, *w);
}
BENCHMARK(BM_FieldWillow584x526)->Unit(benchmark::kMillisecond);

// Larger than the budget's map: 480k cells, 271k of them free space.
void BM_FieldGrass800x600(benchmark::State& state) {
  World* w = grass();
  if (w == nullptr) {
    state.SkipWithError("../shared/maps/grass.yaml is absent");
    return;
  }
  run_fields(state, *w);
}
BENCHMARK(BM_FieldGrass800x600)->Unit(benchmark::kMillisecond);

// Descending the field from a far point and string pulling the path.
void BM_PathOffice800x300(benchmark::State& state) {
  World& w = office();
  w.field.compute(w.points[0]);
  Path path;
  std::size_t i = 1, waypoints = 0, paths = 0;
  for (auto _ : state) {
    const PathStatus s = w.field.path_to_source(w.points[i++ % w.points.size()], path);
    benchmark::DoNotOptimize(s);
    waypoints += path.waypoints.size();
    ++paths;
  }
  state.counters["waypoints"] = static_cast<double>(waypoints) / static_cast<double>(paths);
}
BENCHMARK(BM_PathOffice800x300)->Unit(benchmark::kMicrosecond);

// Once per map: the distance transform, components and sampling index.
void BM_FreeSpaceOffice800x300(benchmark::State& state) {
  const OccupancyGrid g = office_grid();
  for (auto _ : state) {
    FreeSpace fs(g);
    benchmark::DoNotOptimize(fs.free_cells());
  }
}
BENCHMARK(BM_FreeSpaceOffice800x300)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
