// Tests of the plans on the roadmap graph: two robots (the open path over G2, hand-checked on a
// path graph, against brute force over link orders on random roadmaps), the greedy for 3 to 8
// robots (every link measured, each step the cheapest that adds a link, checked by brute force
// over all configurations for 3 robots), consistency, and refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "common/rng.hpp"
#include "planning/graph_plan.hpp"
#include "tests/support/error_text.hpp"

namespace commap::planning {
namespace {

RoadmapGraph path_graph(int n) {
  RoadmapGraph g;
  for (int i = 0; i < n; ++i) g.nodes.push_back({static_cast<double>(i), 0.0});
  for (int i = 1; i < n; ++i) g.edges.push_back({i - 1, i, 1, 1.0});
  return g;
}

RoadmapGraph random_graph(int n, SplitMix64& rng) {
  RoadmapGraph g;
  for (int i = 0; i < n; ++i) g.nodes.push_back({static_cast<double>(i), 0.0});
  for (int i = 1; i < n; ++i) g.edges.push_back({static_cast<int>(rng.next() % static_cast<std::uint64_t>(i)), i, 1, 1.0});
  for (int e = 0; e < n / 2; ++e) {
    const int a = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n)), b = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n));
    if (a != b) g.edges.push_back({a, b, 1, 1.0});
  }
  return g;
}

std::vector<Link> random_links(int n, std::size_t count, SplitMix64& rng) {
  std::vector<Link> links;
  while (links.size() < count) {
    const int a = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n)), b = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n));
    if (a < b && std::find(links.begin(), links.end(), Link{a, b}) == links.end()) links.push_back({a, b});
  }
  return links;
}

TEST(GraphPlan, TwoRobotsOnAPathHandChecked) {
  // 0-1-2-3, R = {01, 12, 23, 03}, start {0, 1}: measure 01 there, then 12 (2 moves: 0 -> 2 or
  // 1 -> 2 and 0 -> 1), 23 (2), 03 (2): 6 moves. Ending with 23 after 03 costs 2 too; no plan does
  // better, as each of the three other links is 2 moves from every other.
  const MoveTable d(path_graph(4));
  const std::vector<Link> links = {{0, 1}, {1, 2}, {2, 3}, {0, 3}};
  auto r = plan_graph(d, links, {0, 1});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const GraphPlan& p = r.value();
  EXPECT_EQ(p.total_moves, 6);
  EXPECT_TRUE(p.optimal);
  EXPECT_TRUE(p.complete);
  EXPECT_EQ(p.method, "held-karp");
  EXPECT_EQ(p.steps.size(), 5u);  // the start and one configuration per link
  EXPECT_EQ(commap::test::error_text(check_graph_plan(d, links, p)), "");
  EXPECT_EQ(p.measured[0], (std::vector<int>{0}));
}

// check_graph_plan names what makes a plan inconsistent.
TEST(GraphPlan, AnInconsistentPlanIsNamed) {
  const MoveTable d(path_graph(4));
  const std::vector<Link> links = {{0, 1}, {1, 2}, {2, 3}, {0, 3}};
  auto r = plan_graph(d, links, {0, 1});
  ASSERT_TRUE(r.ok()) << r.error().message;
  GraphPlan p = r.value();
  p.total_moves += 1;
  EXPECT_EQ(commap::test::error_text(check_graph_plan(d, links, p)), "total moves 7 is not the sum of the steps' 6");
  p = r.value();
  p.steps[1][1] = p.steps[1][0];
  EXPECT_EQ(commap::test::error_text(check_graph_plan(d, links, p)),
            "step 1: two robots on node " + std::to_string(p.steps[1][0]));
}

TEST(GraphPlan, TwoRobotsMatchBruteForceOverLinkOrders) {
  SplitMix64 rng(17);
  for (int trial = 0; trial < 25; ++trial) {
    const int n = 5 + static_cast<int>(rng.next() % 6);
    const MoveTable d(random_graph(n, rng));
    const std::vector<Link> links = random_links(n, 2 + rng.next() % 5, rng);
    auto r = plan_graph(d, links, {0, 1});
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(commap::test::error_text(check_graph_plan(d, links, r.value())), "");
    // Brute force: every order of the links, each taken the cheaper way round from where the
    // robots are.
    std::vector<int> o(links.size());
    std::iota(o.begin(), o.end(), 0);
    std::int64_t best = INT64_MAX;
    do {
      int a = 0, b = 1;
      std::int64_t s = 0;
      for (const int li : o) {
        const Link& l = links[static_cast<std::size_t>(li)];
        const int x = d(a, l.a) + d(b, l.b), y = d(a, l.b) + d(b, l.a);
        s += std::min(x, y);
        if (x <= y) a = l.a, b = l.b;
        else a = l.b, b = l.a;
      }
      best = std::min(best, s);
    } while (std::next_permutation(o.begin(), o.end()));
    EXPECT_EQ(r.value().total_moves, best);
  }
}

TEST(GraphPlan, GreedyStepsAreTheCheapestThatAddALink) {
  // Three robots: after each step, no configuration of 3 distinct nodes that measures a link not
  // yet measured is cheaper to reach (robots' own moves) than the one the plan took.
  SplitMix64 rng(19);
  for (int trial = 0; trial < 15; ++trial) {
    const int n = 6 + static_cast<int>(rng.next() % 5);
    const MoveTable d(random_graph(n, rng));
    const std::vector<Link> links = random_links(n, 3 + rng.next() % 8, rng);
    auto r = plan_graph(d, links, {0, 1, 2});
    ASSERT_TRUE(r.ok()) << r.error().message;
    const GraphPlan& p = r.value();
    EXPECT_TRUE(p.complete);
    EXPECT_EQ(p.method, "greedy");
    EXPECT_EQ(commap::test::error_text(check_graph_plan(d, links, p)), "");
    std::vector<char> done(links.size(), 0);
    for (const int li : p.measured[0]) done[static_cast<std::size_t>(li)] = 1;
    for (std::size_t s = 1; s < p.steps.size(); ++s) {
      EXPECT_FALSE(p.measured[s].empty()) << "step " << s << " measures nothing new";
      int best = 1 << 20;
      for (int x = 0; x < n; ++x)
        for (int y = 0; y < n; ++y)
          for (int z = 0; z < n; ++z) {
            if (x == y || y == z || x == z) continue;
            const int c[3] = {x, y, z};
            bool adds = false;
            for (std::size_t li = 0; li < links.size(); ++li)
              if (!done[li] && std::count(c, c + 3, links[li].a) && std::count(c, c + 3, links[li].b)) adds = true;
            if (!adds) continue;
            best = std::min(best, d(p.steps[s - 1][0], x) + d(p.steps[s - 1][1], y) + d(p.steps[s - 1][2], z));
          }
      EXPECT_EQ(p.moves[s], best) << "trial " << trial << " step " << s;
      for (const int li : p.measured[s]) done[static_cast<std::size_t>(li)] = 1;
    }
  }
}

TEST(GraphPlan, GreedyForLargerTeamsMeasuresEverything) {
  SplitMix64 rng(23);
  for (int k = 2; k <= kMaxGraphRobots; ++k) {
    const MoveTable d(random_graph(20, rng));
    const std::vector<Link> links = random_links(20, 40, rng);
    std::vector<int> start(static_cast<std::size_t>(k));
    std::iota(start.begin(), start.end(), 0);
    GraphPlanOptions o;
    o.method = GraphPlanMethod::kGreedy;
    auto r = plan_graph(d, links, start, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r.value().complete);
    EXPECT_EQ(commap::test::error_text(check_graph_plan(d, links, r.value())), "") << "k " << k;
  }
}

TEST(GraphPlan, Refusals) {
  const MoveTable d(path_graph(4));
  const std::vector<Link> links = {{0, 1}};
  EXPECT_FALSE(plan_graph(d, links, {0}).ok());
  EXPECT_FALSE(plan_graph(d, links, {0, 0}).ok());
  EXPECT_FALSE(plan_graph(d, links, {0, 7}).ok());
  EXPECT_FALSE(plan_graph(d, {{0, 5}}, {0, 1}).ok());
  GraphPlanOptions tsp;
  tsp.method = GraphPlanMethod::kTsp;
  auto r = plan_graph(d, links, {0, 1, 2}, tsp);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("2 robots"), std::string::npos);
  RoadmapGraph split = path_graph(4);
  split.edges.pop_back();
  EXPECT_FALSE(plan_graph(MoveTable(split), links, {0, 1}).ok());
}

}  // namespace
}  // namespace commap::planning
