// Seed 001's plans on the roadmap graph: for 2 robots the minimum-cost open path over G2 (one
// node per link; open_path_tsp.hpp), for 3 and more the seed's greedy rule (the next
// configuration adds measured links at the least cost). A plan is the robots' places at each
// step, robot by robot, so a team can drive it. Planning-time code (allocates).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "planning/exploration_graph.hpp"
#include "planning/open_path_tsp.hpp"
#include "planning/roadmap_graph.hpp"

namespace commap::planning {

enum class GraphPlanMethod : std::uint8_t {
  kAuto,    // 2 robots: the open-path TSP; more: greedy
  kTsp,     // 2 robots only
  kGreedy,  // any team
};

struct GraphPlanOptions {
  GraphPlanMethod method = GraphPlanMethod::kAuto;
  OpenPathOptions tsp;              // 2 robots
  std::uint64_t max_greedy_work = 400000000;  // candidate (link, robot pair) evaluations
  StopFn stop = nullptr;            // the greedy's (the TSP has its own in `tsp`)
  void* stop_ctx = nullptr;
};

struct GraphPlan {
  int robots = 0;
  std::vector<Configuration> steps;  // steps[s][r]: robot r's G1 node at step s; steps[0]: the start
  std::vector<std::int32_t> moves;   // moves[s]: from step s - 1 to s (moves[0] = 0)
  std::vector<std::vector<int>> measured;  // indexes into the links first measured at step s
  std::int64_t total_moves = 0;
  std::int64_t lower_bound = 0;      // TSP plans: no plan through G2 costs less; greedy: 0 (none)
  bool optimal = false;              // TSP plans proven optimal
  bool complete = false;             // every link measured (false only when a budget ended it)
  std::string method;                // "held-karp", "local-search" or "greedy"
  std::uint64_t work = 0;
  // (total - bound) / bound in percent; 0 when the bound is 0.
  double gap_percent() const {
    return lower_bound > 0 ? 100.0 * static_cast<double>(total_moves - lower_bound) / static_cast<double>(lower_bound) : 0.0;
  }
};

// The plan for `start` (one distinct G1 node per robot, 2..kMaxGraphRobots robots) to measure
// every link. Error for a bad start (node out of range, two robots on one node), a link that
// names no node, a TSP asked for other than 2 robots, or more links than the TSP's matrix holds.
Result<GraphPlan> plan_graph(const MoveTable& d, const std::vector<Link>& links, const std::vector<int>& start,
                             const GraphPlanOptions& options = {});

// The open-path instance of G2 for a start configuration of two robots (exposed for tests and
// benchmarks): node i is links[i]; costs are configuration_moves.
OpenPathInstance g2_instance(const MoveTable& d, const std::vector<Link>& links, int start_a, int start_b);

// Whether `plan` is consistent: each step a configuration of distinct nodes, its moves the fewest
// for the robots' own moves (sum of d), and every link measured at some step; an Error says what
// is wrong.
Status check_graph_plan(const MoveTable& d, const std::vector<Link>& links, const GraphPlan& plan);

}  // namespace commap::planning
