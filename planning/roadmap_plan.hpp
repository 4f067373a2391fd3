// The whole roadmap-graph pipeline of seed 001 for one team, as commap-plan and the simulator's
// graph strategy run it: G1 (given, or from a map), R (given with G1, or every pair within
// R_c), the robots' start nodes (the nodes nearest their start places), G_k's counts, and the
// plan. Planning-time code (allocates).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "common/vec2.hpp"
#include "planning/exploration_graph.hpp"
#include "planning/graph_plan.hpp"
#include "planning/roadmap_graph.hpp"

namespace commap::planning {

struct RoadmapPlanRequest {
  int robots = 2;
  double range_m = 50.0;       // R_c, when the graph brings no links
  int cap = -1;                // G_k's edge cap; -1: the seed's (2 for G2, 6 for 3 robots or more)
  bool count_gk = true;        // build G_k to count it (the plan itself does not need it)
  std::vector<Vec2> starts;    // one place per robot; empty: the robots start on nodes 0..k-1
  GraphPlanOptions plan;
};

struct RoadmapPlan {
  RoadmapGraph g1;
  std::vector<Link> links;
  std::vector<int> start_nodes;
  std::optional<ExplorationGraph> gk;  // when counted
  std::string gk_note;                 // why G_k was not counted, if it was not
  GraphPlan plan;
};

// The seed's cap for a team: 2 moves for G2, 6 for G3 (and larger teams).
int seed_cap(int robots);

// Error when G1 is unsound, a start place is not finite, there are more robots than nodes, R or
// the plan cannot be made. Start nodes: each robot in turn takes the nearest node (straight
// distance) no earlier robot took.
Result<RoadmapPlan> plan_on_roadmap(RoadmapGraph g1, const RoadmapPlanRequest& request);

}  // namespace commap::planning
