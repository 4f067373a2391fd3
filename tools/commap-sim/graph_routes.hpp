// commap-sim's graph strategy: the team's plan of seed 001 on the simulated map (a roadmap of
// --graph-cell squares, links within --graph-range, the robots' start places; planning/
// roadmap_plan.hpp) turned into each robot's route, its place at every step.
#pragma once

#include <string>
#include <vector>

#include "common/result.hpp"
#include "firmware/mission/config.hpp"
#include "tools/commap-sim/options.hpp"
#include "tools/commap-sim/sim_world.hpp"

namespace commap::sim {

struct GraphRoutes {
  std::vector<firmware::GraphRoute> routes;  // one per robot
  std::size_t nodes = 0, links = 0, steps = 0;
  long long total_moves = 0;
  std::string method;
  bool truncated = false;  // the plan had more steps than a route holds
};

// Error when the roadmap or the plan cannot be made (the message names the flag to change).
Result<GraphRoutes> graph_routes(const SimOptions& o, const SimWorld& world);

}  // namespace commap::sim
