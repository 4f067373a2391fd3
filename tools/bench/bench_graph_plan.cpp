// Benchmarks of seed 001's two-robot plan (issue 11's targets): the minimum-cost open path over
// G2 for 16 links proven optimal (Held-Karp; target <= 1 s) and for 100 links within 10 % of its
// lower bound (local search and the 1-tree bound; target <= 1 s). The instances are the office's
// roadmap (squares of 8 m) with the first N links within 10 m, the robots starting on the first
// link's nodes. Counters: the plan's moves, its bound, the gap (%), optimal (1/0). Run pinned:
// taskset -c 0 build/bench/bench_graph_plan. (A file of its own rather than bench_planning.cpp,
// which the Region Mapping work edits at the same time.)
#include <benchmark/benchmark.h>

#include <optional>
#include <vector>

#include "planning/environments.hpp"
#include "planning/graph_plan.hpp"
#include "planning/roadmap_graph.hpp"

namespace {

using namespace commap::planning;

struct Office {
  Office() {
    auto env = load_environment("office");
    if (!env.ok()) return;
    const FreeSpace fs(env.value().grid);
    auto g = roadmap_from_map(fs, {8.0, 0});
    if (!g.ok()) return;
    auto l = radiomap_within(g.value(), 10.0);
    if (!l.ok()) return;
    links = std::move(l.value());
    moves.emplace(g.value());
  }
  std::vector<Link> links;
  std::optional<MoveTable> moves;
};

const Office& office() {
  static const Office o;
  return o;
}

void plan_first(benchmark::State& state, std::size_t n_links) {
  const Office& o = office();
  if (!o.moves || o.links.size() < n_links) {
    state.SkipWithError("the office roadmap did not load or has too few links");
    return;
  }
  const std::vector<Link> links(o.links.begin(), o.links.begin() + static_cast<std::ptrdiff_t>(n_links));
  GraphPlan last;
  for (auto _ : state) {
    auto r = plan_graph(*o.moves, links, {links[0].a, links[0].b});
    if (!r.ok()) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    last = std::move(r.value());
    benchmark::DoNotOptimize(last.total_moves);
  }
  state.counters["links"] = static_cast<double>(n_links);
  state.counters["moves"] = static_cast<double>(last.total_moves);
  state.counters["bound"] = static_cast<double>(last.lower_bound);
  state.counters["gap_pct"] = last.gap_percent();
  state.counters["optimal"] = last.optimal ? 1 : 0;
}

void BM_G2Plan16Links(benchmark::State& state) { plan_first(state, 16); }
BENCHMARK(BM_G2Plan16Links)->Unit(benchmark::kMillisecond);
void BM_G2Plan100Links(benchmark::State& state) { plan_first(state, 100); }
BENCHMARK(BM_G2Plan100Links)->Unit(benchmark::kMillisecond);
void BM_G2Plan300Links(benchmark::State& state) { plan_first(state, 300); }
BENCHMARK(BM_G2Plan300Links)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
