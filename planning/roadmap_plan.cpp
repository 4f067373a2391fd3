// G1 and R to a team's plan, with G_k's counts (roadmap_plan.hpp).
#include "planning/roadmap_plan.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace commap::planning {

int seed_cap(int robots) { return robots <= 2 ? 2 : 6; }

Result<RoadmapPlan> plan_on_roadmap(RoadmapGraph g1, const RoadmapPlanRequest& req) {
  if (Status s = check_roadmap(g1); !s) return Error{"roadmap: " + s.error().message};
  const int k = req.robots;
  if (k < 2 || k > kMaxGraphRobots) return Error{"roadmap plan: robots must be 2.." + std::to_string(kMaxGraphRobots)};
  if (static_cast<std::size_t>(k) > g1.nodes.size())
    return Error{"roadmap plan: " + std::to_string(k) + " robots need as many nodes; G1 has " + std::to_string(g1.nodes.size())};
  RoadmapPlan out;
  if (!g1.links.empty()) {
    out.links = g1.links;
  } else {
    auto r = radiomap_within(g1, req.range_m, kMaxOpenPathNodes);
    if (!r.ok()) return r.error();
    out.links = std::move(r.value());
  }
  if (out.links.empty()) return Error{"roadmap plan: R has no links (no two nodes within the range)"};
  if (!req.starts.empty() && req.starts.size() != static_cast<std::size_t>(k))
    return Error{"roadmap plan: " + std::to_string(req.starts.size()) + " start places for " + std::to_string(k) + " robots"};
  std::vector<char> taken(g1.nodes.size(), 0);
  for (int i = 0; i < k; ++i) {
    int best = -1;
    if (req.starts.empty()) {
      best = i;
    } else {
      const Vec2 p = req.starts[static_cast<std::size_t>(i)];
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) return Error{"roadmap plan: robot " + std::to_string(i) + "'s start is not finite"};
      double bd = std::numeric_limits<double>::infinity();
      for (std::size_t v = 0; v < g1.nodes.size(); ++v)
        if (!taken[v] && distance(p, g1.nodes[v]) < bd) bd = distance(p, g1.nodes[v]), best = static_cast<int>(v);
    }
    taken[static_cast<std::size_t>(best)] = 1;
    out.start_nodes.push_back(best);
  }
  const MoveTable d(g1);
  if (req.count_gk) {
    ExplorationOptions eo;
    eo.robots = k;
    eo.cap = req.cap < 0 ? seed_cap(k) : req.cap;
    if (k > kMaxExplicitRobots) {
      out.gk_note = "G_k is built for at most " + std::to_string(kMaxExplicitRobots) + " robots";
    } else if (auto gk = build_exploration_graph(d, out.links, eo); gk.ok()) {
      out.gk = std::move(gk.value());
    } else {
      out.gk_note = gk.error().message;
    }
  }
  auto plan = plan_graph(d, out.links, out.start_nodes, req.plan);
  if (!plan.ok()) return plan.error();
  out.plan = std::move(plan.value());
  out.g1 = std::move(g1);
  return out;
}

}  // namespace commap::planning
