// The multirobot exploration graph G_k of the second seed (001, section III): one node per
// configuration of k robots on G1 that measures at least one link of R (for 2 robots exactly one
// node per link), an edge between two configurations whose fewest total moves is within a cap
// (the seed's 2 for G2 and 6 for G3; 0: no cap, G_k complete as the seed defines it).
// Planning-time code (allocates).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/result.hpp"
#include "planning/roadmap_graph.hpp"

namespace commap::planning {

// Robots a configuration can hold (the firmware's team is at most 8).
inline constexpr int kMaxGraphRobots = 8;
// Robots for which G_k is built explicitly (the matching between configurations is taken over
// all k! assignments); the greedy plan (graph_plan.hpp) needs no G_k and takes up to 8.
inline constexpr int kMaxExplicitRobots = 5;

using Configuration = std::array<int, kMaxGraphRobots>;  // the first k entries: G1 nodes

// Fewest total moves taking k robots from configuration a to configuration b when the robots may
// swap roles (the minimum over the k! assignments of a's robots to b's places; the seed's cost:
// {2, 6} to {1, 5} is 2 moves in its Figure 6). `assign`, when given, receives for each robot i
// of a the index in b it goes to. k in 1..kMaxExplicitRobots.
std::int32_t configuration_moves(const MoveTable& d, const int* a, const int* b, int k, int* assign = nullptr);

// Links measured by a configuration: the pairs of its places that are links of R.
class LinkSet {
 public:
  LinkSet(std::size_t nodes, const std::vector<Link>& links);
  bool has(int a, int b) const { return bits_[static_cast<std::size_t>(a) * n_ + static_cast<std::size_t>(b)] != 0; }
  std::size_t nodes() const { return n_; }

 private:
  std::size_t n_;
  std::vector<std::uint8_t> bits_;
};

struct ExplorationOptions {
  int robots = 2;
  int cap = 2;                       // edges of cost <= cap; 0 or less: every pair (complete)
  std::size_t max_nodes = 100000;    // refuse larger vertex sets
  std::uint64_t max_work = 400000000;  // configuration pairs x assignments tried, at most
};

struct ExplorationGraph {
  int robots = 0;
  int cap = 0;
  std::vector<Configuration> nodes;  // k = 2: nodes[i] is links[i]; k >= 3: sorted places
  std::uint64_t edges = 0;           // |E_k|: unordered pairs of nodes within the cap
};

// Seed 001's Algorithm 1 (k = 2) and Algorithms 2-3 (k = 3), generalised to k robots: every set
// of k distinct G1 nodes with at least one link of R among its pairs, in lexicographic order.
// Error when k is outside 2..kMaxExplicitRobots, a link names no node, the vertex set would
// exceed max_nodes or counting the edges would take more than max_work.
Result<ExplorationGraph> build_exploration_graph(const MoveTable& d, const std::vector<Link>& links,
                                                 const ExplorationOptions& options);

}  // namespace commap::planning
