// The minimum-cost open path of seed 001's two-robot plan: from a start (the robots' first
// configuration) visit every node of G2 once, ending anywhere. Exact by Held-Karp dynamic
// programming over subsets on small instances (proven optimal); beyond, nearest neighbour,
// 2-opt and Or-opt with random kicks (iterated local search), and a Held-Karp 1-tree lower bound
// (subgradient ascent) so the gap is known. Budgets are work counters and a StopFn: no clocks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace commap::planning {

using StopFn = bool (*)(void* context);  // as pm_planner.hpp: true when the caller's budget is spent

// A symmetric instance: n nodes, cost(i, j) = cost(j, i) >= 0, and start[i], the cost from the
// start to node i.
struct OpenPathInstance {
  std::size_t n = 0;
  std::vector<std::int32_t> cost;   // n x n, row-major
  std::vector<std::int32_t> start;  // n
  std::int32_t at(std::size_t i, std::size_t j) const { return cost[i * n + j]; }
};

inline constexpr std::size_t kMaxExactNodes = 20;        // Held-Karp's table: 2^20 x 20 x 4 bytes = 84 MB
inline constexpr std::size_t kMaxOpenPathNodes = 4096;   // the dense matrix: 64 MB

struct OpenPathOptions {
  std::size_t exact_max_nodes = 16;     // Held-Karp up to this many nodes (<= kMaxExactNodes)
  std::uint64_t max_work = 100000000;   // inner steps of the heuristic and the bound, at most
  std::size_t bound_iterations = 0;     // subgradient steps; 0: 50 + 5 n, at most 2000
  std::uint64_t seed = 1;               // the kicks' generator
  StopFn stop = nullptr;                // polled between steps; stops the search early
  void* stop_ctx = nullptr;
};

struct OpenPathResult {
  std::vector<int> order;         // the nodes in visiting order
  std::int64_t cost = 0;          // start to order[0], then along the order
  std::int64_t lower_bound = 0;   // no open path from the start costs less
  bool optimal = false;           // cost == lower_bound (Held-Karp, or the bound met)
  bool stopped = false;           // the budget or the StopFn ended the search
  std::string method;             // "held-karp" or "local-search"
  std::uint64_t work = 0;
  // (cost - lower_bound) / lower_bound; 0 when both are 0.
  double gap() const {
    return lower_bound > 0 ? static_cast<double>(cost - lower_bound) / static_cast<double>(lower_bound) : 0.0;
  }
};

// Whether the instance is sound (sizes agree, costs >= 0 and symmetric): an Error says what is
// wrong.
Status check_open_path_instance(const OpenPathInstance& instance);

// Error only for an unsound instance or more than kMaxOpenPathNodes nodes.
Result<OpenPathResult> solve_open_path(const OpenPathInstance& instance, const OpenPathOptions& options = {});

// The cost of visiting `order` from the start (order must be a permutation of 0..n-1).
std::int64_t open_path_cost(const OpenPathInstance& instance, const std::vector<int>& order);

// The Held-Karp 1-tree bound alone (iterations subgradient steps), rounded up.
std::int64_t open_path_lower_bound(const OpenPathInstance& instance, std::size_t iterations, std::uint64_t* work = nullptr);

}  // namespace commap::planning
