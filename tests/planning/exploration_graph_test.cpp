// Tests of G_k: hand-counted vertex and edge sets (a path of 4 nodes for G2 and G3, the seed's
// cost of {2, 6} to {1, 5} on a graph of the same shape), the cap, brute-force counts on random
// graphs, and refusals. The seed's own Figure 5 and Figure 8 graphs are drawings the text does
// not give, so their 23 / 75 and 139 / 6045 counts cannot be reproduced (planning/README.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <vector>

#include "common/rng.hpp"
#include "planning/exploration_graph.hpp"

namespace commap::planning {
namespace {

RoadmapGraph path_graph(int n) {
  RoadmapGraph g;
  for (int i = 0; i < n; ++i) g.nodes.push_back({static_cast<double>(i), 0.0});
  for (int i = 1; i < n; ++i) g.edges.push_back({i - 1, i, 1, 1.0});
  return g;
}

TEST(ConfigurationMoves, RobotsMaySwapRoles) {
  const RoadmapGraph g = path_graph(6);  // 0-1-2-3-4-5
  const MoveTable d(g);
  const int a[] = {1, 5}, b[] = {0, 4};
  int assign[2];
  EXPECT_EQ(configuration_moves(d, a, b, 2, assign), 2);  // 1 -> 0 and 5 -> 4
  EXPECT_EQ(assign[0], 0);
  EXPECT_EQ(assign[1], 1);
  const int c[] = {4, 0};
  EXPECT_EQ(configuration_moves(d, a, c, 2, assign), 2);  // the same places named the other way round
  EXPECT_EQ(assign[0], 1);
  // Three robots: {2, 3, 4} to {1, 2, 3} is one robot from 4 to 1 or each one step: 3 moves on a
  // path (the seed's Figure 3 graph, where it is 2, is not a path).
  const int t0[] = {2, 3, 4}, t1[] = {1, 2, 3};
  EXPECT_EQ(configuration_moves(d, t0, t1, 3), 3);
}

TEST(ExplorationGraph, PathOfFourHandCounted) {
  // G1 = 0-1-2-3, R = {01, 12, 23, 03}. G2 costs: 01-12 2, 01-23 4, 01-03 2, 12-23 2, 12-03 2,
  // 23-03 2. G3: all four triples measure a link; costs {012}-{013} 1, {012}-{023} 2,
  // {012}-{123} 3, {013}-{023} 1, {013}-{123} 2, {023}-{123} 1.
  const MoveTable d(path_graph(4));
  const std::vector<Link> links = {{0, 1}, {1, 2}, {2, 3}, {0, 3}};
  struct Case { int robots, cap; std::size_t nodes; std::uint64_t edges; };
  for (const Case c : {Case{2, 1, 4, 0}, Case{2, 2, 4, 5}, Case{2, 3, 4, 5}, Case{2, 4, 4, 6}, Case{2, 0, 4, 6},
                       Case{3, 1, 4, 3}, Case{3, 2, 4, 5}, Case{3, 6, 4, 6}, Case{3, 0, 4, 6}}) {
    auto r = build_exploration_graph(d, links, {c.robots, c.cap});
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r.value().nodes.size(), c.nodes) << "robots " << c.robots << " cap " << c.cap;
    EXPECT_EQ(r.value().edges, c.edges) << "robots " << c.robots << " cap " << c.cap;
  }
  // With R only {0 3}: G3 holds the triples containing both 0 and 3: {013} and {023}.
  auto few = build_exploration_graph(d, {{0, 3}}, {3, 6});
  ASSERT_TRUE(few.ok());
  ASSERT_EQ(few.value().nodes.size(), 2u);
  EXPECT_EQ((std::array<int, 3>{few.value().nodes[0][0], few.value().nodes[0][1], few.value().nodes[0][2]}), (std::array<int, 3>{0, 1, 3}));
  EXPECT_EQ(few.value().edges, 1u);
}

// Brute force: every k-subset by bitmask, costs by trying every assignment with explicit loops.
TEST(ExplorationGraph, MatchesBruteForceOnRandomGraphs) {
  SplitMix64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 4 + static_cast<int>(rng.next() % 7);
    RoadmapGraph g;
    for (int i = 0; i < n; ++i) g.nodes.push_back({static_cast<double>(i), 0.0});
    for (int i = 1; i < n; ++i) g.edges.push_back({static_cast<int>(rng.next() % static_cast<std::uint64_t>(i)), i, 1, 1.0});
    std::vector<Link> links;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (rng.next() % 3 == 0) links.push_back({a, b});
    const MoveTable d(g);
    for (int k = 2; k <= 4; ++k) {
      const int cap = 1 + static_cast<int>(rng.next() % 5);
      std::vector<std::vector<int>> configs;
      if (k == 2) {
        for (const Link& l : links) configs.push_back({l.a, l.b});
      } else {
        for (unsigned mask = 0; mask < (1u << n); ++mask) {
          if (__builtin_popcount(mask) != k) continue;
          std::vector<int> c;
          for (int i = 0; i < n; ++i) if (mask >> i & 1) c.push_back(i);
          bool any = false;
          for (const Link& l : links) any = any || (std::count(c.begin(), c.end(), l.a) && std::count(c.begin(), c.end(), l.b));
          if (any) configs.push_back(c);
        }
        std::sort(configs.begin(), configs.end());
      }
      std::uint64_t edges = 0;
      for (std::size_t i = 0; i < configs.size(); ++i)
        for (std::size_t j = i + 1; j < configs.size(); ++j) {
          std::vector<int> perm(static_cast<std::size_t>(k));
          std::iota(perm.begin(), perm.end(), 0);
          int best = 1 << 20;
          do {
            int s = 0;
            for (int r = 0; r < k; ++r) s += d(configs[i][static_cast<std::size_t>(r)], configs[j][static_cast<std::size_t>(perm[static_cast<std::size_t>(r)])]);
            best = std::min(best, s);
          } while (std::next_permutation(perm.begin(), perm.end()));
          if (best <= cap) ++edges;
        }
      auto r = build_exploration_graph(d, links, {k, cap});
      ASSERT_TRUE(r.ok()) << r.error().message;
      ASSERT_EQ(r.value().nodes.size(), configs.size()) << "n " << n << " k " << k;
      for (std::size_t i = 0; i < configs.size(); ++i)
        for (int x = 0; x < k; ++x) ASSERT_EQ(r.value().nodes[i][static_cast<std::size_t>(x)], configs[i][static_cast<std::size_t>(x)]);
      EXPECT_EQ(r.value().edges, edges) << "n " << n << " k " << k << " cap " << cap;
    }
  }
}

TEST(ExplorationGraph, Refusals) {
  const MoveTable d(path_graph(4));
  const std::vector<Link> links = {{0, 1}};
  EXPECT_FALSE(build_exploration_graph(d, links, {1, 2}).ok());
  EXPECT_FALSE(build_exploration_graph(d, links, {6, 2}).ok());
  EXPECT_FALSE(build_exploration_graph(d, links, {5, 2}).ok());  // 5 robots, 4 nodes
  EXPECT_FALSE(build_exploration_graph(d, {{0, 9}}, {2, 2}).ok());
  EXPECT_FALSE(build_exploration_graph(d, {{2, 2}}, {2, 2}).ok());
  ExplorationOptions small{3, 6};
  small.max_nodes = 1;
  auto r = build_exploration_graph(d, {{0, 1}, {2, 3}}, small);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("more than 1 configurations"), std::string::npos) << r.error().message;
  ExplorationOptions slow{3, 6};
  slow.max_work = 10;
  EXPECT_FALSE(build_exploration_graph(d, {{0, 1}, {2, 3}}, slow).ok());
}

}  // namespace
}  // namespace commap::planning
