// libFuzzer target: the roadmap file (planning/roadmap_graph.hpp). Any bytes must give a graph or
// an Error naming the input, never a crash; a graph it accepts must be sound (ids in range,
// connected), survive a round trip through format_roadmap, and plan: G2's vertex set and a greedy
// plan for 2 robots when the graph is small.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "planning/graph_plan.hpp"
#include "planning/roadmap_graph.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace commap::planning;
  if (size > 1u << 16) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto r = parse_roadmap(text, "fuzz.roadmap");
  if (!r.ok()) {
    if (r.error().message.rfind("fuzz.roadmap", 0) != 0) std::abort();
    return 0;
  }
  const RoadmapGraph& g = r.value();
  if (!check_roadmap(g)) std::abort();
  const auto again = parse_roadmap(format_roadmap(g), "again");
  if (!again.ok() || again.value().nodes.size() != g.nodes.size() || again.value().edges.size() != g.edges.size() ||
      again.value().links != g.links)
    std::abort();
  if (g.nodes.size() < 2 || g.nodes.size() > 64 || g.links.size() > 64) return 0;
  const MoveTable d(g);
  if (!d.connected()) std::abort();
  const auto g2 = build_exploration_graph(d, g.links, {2, 2});
  if (!g2.ok() || g2.value().nodes.size() != g.links.size()) std::abort();
  GraphPlanOptions o;
  o.method = GraphPlanMethod::kGreedy;
  const auto plan = plan_graph(d, g.links, {0, 1}, o);
  if (!plan.ok() || !plan.value().complete || !check_graph_plan(d, g.links, plan.value())) std::abort();
  return 0;
}
