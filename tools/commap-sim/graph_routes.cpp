// The graph strategy's routes from the roadmap plan (graph_routes.hpp).
#include "tools/commap-sim/graph_routes.hpp"

#include "planning/roadmap_plan.hpp"

namespace commap::sim {

Result<GraphRoutes> graph_routes(const SimOptions& o, const SimWorld& world) {
  const planning::FreeSpace& fs = world.free_space();
  const int component = fs.component(Vec2{world.starts()[0].x, world.starts()[0].y});
  auto g1 = planning::roadmap_from_map(fs, {o.graph_cell_m, component < 0 ? 0 : component});
  if (!g1.ok()) return Error{"--graph-cell: " + g1.error().message};
  planning::RoadmapPlanRequest req;
  req.robots = o.robots;
  req.range_m = o.graph_range_m;
  req.count_gk = false;
  for (int i = 0; i < o.robots; ++i) req.starts.push_back({world.starts()[static_cast<std::size_t>(i)].x, world.starts()[static_cast<std::size_t>(i)].y});
  // Budgets by work (the simulator's results must not depend on the machine).
  req.plan.tsp.max_work = 50000000;
  auto plan = planning::plan_on_roadmap(std::move(g1.value()), req);
  if (!plan.ok()) return Error{"--graph-range / --graph-cell: " + plan.error().message};
  const planning::RoadmapPlan& p = plan.value();
  GraphRoutes out;
  out.nodes = p.g1.nodes.size();
  out.links = p.links.size();
  out.steps = p.plan.steps.size();
  out.total_moves = p.plan.total_moves;
  out.method = p.plan.method;
  out.routes.resize(static_cast<std::size_t>(o.robots));
  for (const planning::Configuration& c : p.plan.steps)
    for (int r = 0; r < o.robots; ++r)
      if (!out.routes[static_cast<std::size_t>(r)].push_back(p.g1.nodes[static_cast<std::size_t>(c[static_cast<std::size_t>(r)])]))
        out.truncated = true;
  return out;
}

}  // namespace commap::sim
