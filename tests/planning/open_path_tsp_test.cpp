// Tests of the open-path TSP: Held-Karp against brute force over every order, the local search
// against brute force and within its reported bound, the bound never above the optimum, G2
// instances of random roadmaps, budgets and stops, and unsound instances.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "common/rng.hpp"
#include "planning/graph_plan.hpp"
#include "planning/open_path_tsp.hpp"

namespace commap::planning {
namespace {

OpenPathInstance random_instance(std::size_t n, SplitMix64& rng, bool metric) {
  OpenPathInstance p;
  p.n = n;
  p.cost.assign(n * n, 0);
  p.start.resize(n);
  if (metric) {  // points on a 20 x 20 grid, Manhattan distances: integer and metric
    std::vector<std::pair<int, int>> pt(n + 1);
    for (auto& q : pt) q = {static_cast<int>(rng.next() % 20), static_cast<int>(rng.next() % 20)};
    auto md = [&](std::size_t a, std::size_t b) { return std::abs(pt[a].first - pt[b].first) + std::abs(pt[a].second - pt[b].second); };
    for (std::size_t i = 0; i < n; ++i) {
      p.start[i] = md(n, i);
      for (std::size_t j = 0; j < n; ++j) p.cost[i * n + j] = md(i, j);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      p.start[i] = static_cast<std::int32_t>(rng.next() % 50);
      for (std::size_t j = i + 1; j < n; ++j) p.cost[i * n + j] = p.cost[j * n + i] = static_cast<std::int32_t>(rng.next() % 50);
    }
  }
  return p;
}

std::int64_t brute_force(const OpenPathInstance& p) {
  std::vector<int> o(p.n);
  std::iota(o.begin(), o.end(), 0);
  std::int64_t best = INT64_MAX;
  do best = std::min(best, open_path_cost(p, o));
  while (std::next_permutation(o.begin(), o.end()));
  return best;
}

bool is_permutation_of_n(const std::vector<int>& o, std::size_t n) {
  std::vector<int> s = o;
  std::sort(s.begin(), s.end());
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i] != static_cast<int>(i)) return false;
  return s.size() == n;
}

TEST(OpenPathTsp, HeldKarpEqualsBruteForce) {
  SplitMix64 rng(3);
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t n = 1 + static_cast<std::size_t>(rng.next() % 8);
    const OpenPathInstance p = random_instance(n, rng, trial % 2 == 0);
    auto r = solve_open_path(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r.value().method, "held-karp");
    EXPECT_TRUE(r.value().optimal);
    ASSERT_TRUE(is_permutation_of_n(r.value().order, n));
    EXPECT_EQ(r.value().cost, open_path_cost(p, r.value().order));
    EXPECT_EQ(r.value().cost, brute_force(p)) << "n " << n;
    EXPECT_EQ(r.value().lower_bound, r.value().cost);
  }
}

TEST(OpenPathTsp, LocalSearchIsWithinItsBoundOfBruteForce) {
  SplitMix64 rng(5);
  OpenPathOptions heuristic;
  heuristic.exact_max_nodes = 0;  // always the local search
  for (int trial = 0; trial < 40; ++trial) {
    const std::size_t n = 2 + static_cast<std::size_t>(rng.next() % 7);
    const OpenPathInstance p = random_instance(n, rng, trial % 2 == 0);
    auto r = solve_open_path(p, heuristic);
    ASSERT_TRUE(r.ok());
    const OpenPathResult& res = r.value();
    EXPECT_EQ(res.method, "local-search");
    ASSERT_TRUE(is_permutation_of_n(res.order, n));
    EXPECT_EQ(res.cost, open_path_cost(p, res.order));
    const std::int64_t opt = brute_force(p);
    EXPECT_GE(res.cost, opt);
    EXPECT_LE(res.lower_bound, opt) << "the bound is above the optimum, n " << n;
    if (res.optimal) {
      EXPECT_EQ(res.cost, opt);
    }
  }
}

TEST(OpenPathTsp, BoundIsTightOnMetricInstances) {
  // The 1-tree bound against Held-Karp's optimum on 14-node metric instances: never above it,
  // and within 10 % on average (Held-Karp bounds are typically within a few percent).
  SplitMix64 rng(9);
  double ratio = 0;
  const int trials = 20;
  for (int trial = 0; trial < trials; ++trial) {
    const OpenPathInstance p = random_instance(14, rng, true);
    auto exact = solve_open_path(p);
    ASSERT_TRUE(exact.ok());
    const std::int64_t lb = open_path_lower_bound(p, 200);
    ASSERT_LE(lb, exact.value().cost);
    ratio += static_cast<double>(lb) / static_cast<double>(exact.value().cost);
    OpenPathOptions h;
    h.exact_max_nodes = 0;
    auto ls = solve_open_path(p, h);
    ASSERT_TRUE(ls.ok());
    EXPECT_GE(ls.value().cost, exact.value().cost);
    EXPECT_LE(ls.value().lower_bound, exact.value().cost);
  }
  EXPECT_GT(ratio / trials, 0.9);
}

TEST(OpenPathTsp, G2OfRandomRoadmapsHeuristicMeetsHeldKarp) {
  // 12-link G2 instances: the local search finds Held-Karp's optimum on most.
  SplitMix64 rng(21);
  int equal = 0;
  for (int trial = 0; trial < 10; ++trial) {
    RoadmapGraph g;
    const int n = 12;
    for (int i = 0; i < n; ++i) g.nodes.push_back({static_cast<double>(i), 0.0});
    for (int i = 1; i < n; ++i) g.edges.push_back({static_cast<int>(rng.next() % static_cast<std::uint64_t>(i)), i, 1, 1.0});
    std::vector<Link> links;
    while (links.size() < 12) {
      const int a = static_cast<int>(rng.next() % n), b = static_cast<int>(rng.next() % n);
      if (a < b && std::find(links.begin(), links.end(), Link{a, b}) == links.end()) links.push_back({a, b});
    }
    const MoveTable d(g);
    const OpenPathInstance p = g2_instance(d, links, 0, 1);
    auto exact = solve_open_path(p);
    OpenPathOptions h;
    h.exact_max_nodes = 0;
    auto ls = solve_open_path(p, h);
    ASSERT_TRUE(exact.ok() && ls.ok());
    EXPECT_GE(ls.value().cost, exact.value().cost);
    EXPECT_LE(ls.value().lower_bound, exact.value().cost);
    if (ls.value().cost == exact.value().cost) ++equal;
  }
  EXPECT_GE(equal, 8);
}

bool stop_now(void*) { return true; }

TEST(OpenPathTsp, BudgetsEndTheSearchWithAPath) {
  SplitMix64 rng(13);
  const OpenPathInstance p = random_instance(200, rng, true);
  OpenPathOptions o;
  o.max_work = 1000;
  auto r = solve_open_path(p, o);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(is_permutation_of_n(r.value().order, 200));
  EXPECT_EQ(r.value().cost, open_path_cost(p, r.value().order));
  EXPECT_LE(r.value().lower_bound, r.value().cost);
  OpenPathOptions s;
  s.stop = stop_now;
  auto st = solve_open_path(p, s);
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(is_permutation_of_n(st.value().order, 200));
  EXPECT_TRUE(st.value().stopped);
  // Held-Karp stopped at once falls back to the local search.
  const OpenPathInstance small = random_instance(15, rng, true);
  auto hk = solve_open_path(small, s);
  ASSERT_TRUE(hk.ok());
  EXPECT_EQ(hk.value().method, "local-search");
  EXPECT_TRUE(is_permutation_of_n(hk.value().order, 15));
}

TEST(OpenPathTsp, RefusesUnsoundInstances) {
  OpenPathInstance p;
  p.n = 2;
  p.cost = {0, 1, 2, 0};
  p.start = {0, 0};
  auto r = solve_open_path(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("not symmetric"), std::string::npos);
  p.cost = {0, -1, -1, 0};
  EXPECT_FALSE(solve_open_path(p).ok());
  p.cost = {0, 1, 1};
  EXPECT_FALSE(solve_open_path(p).ok());
  p.cost = {0, 1, 1, 0};
  p.start = {0};
  EXPECT_FALSE(solve_open_path(p).ok());
  OpenPathInstance empty;
  auto e = solve_open_path(empty);
  ASSERT_TRUE(e.ok());
  EXPECT_TRUE(e.value().order.empty());
  EXPECT_EQ(e.value().cost, 0);
}

}  // namespace
}  // namespace commap::planning
