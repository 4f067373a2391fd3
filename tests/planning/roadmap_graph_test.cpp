// Tests of the roadmap graph G1 and the radiomap R: the square decomposition of hand-made maps
// with known nodes and edges (an open room; a wall through a square, which splits it), the
// office map, the text format (round trip and every kind of bad input), radiomap ranges and the
// all-pairs fewest moves against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "common/rng.hpp"
#include "planning/environments.hpp"
#include "planning/roadmap_graph.hpp"
#include "tests/support/error_text.hpp"

namespace commap::planning {
namespace {

std::vector<std::pair<int, int>> edge_pairs(const RoadmapGraph& g) {
  std::vector<std::pair<int, int>> p;
  for (const RoadmapEdge& e : g.edges) p.emplace_back(std::min(e.a, e.b), std::max(e.a, e.b));
  std::sort(p.begin(), p.end());
  return p;
}

// The node whose place is in the rectangle [x0, x1] x [y0, y1] (exactly one), else -1.
int node_in(const RoadmapGraph& g, double x0, double x1, double y0, double y1) {
  int found = -1;
  for (std::size_t i = 0; i < g.nodes.size(); ++i)
    if (g.nodes[i].x >= x0 && g.nodes[i].x <= x1 && g.nodes[i].y >= y0 && g.nodes[i].y <= y1) {
      if (found >= 0) return -1;
      found = static_cast<int>(i);
    }
  return found;
}

TEST(RoadmapFromMap, OpenRoomIsAGridOfSquares) {
  // 4 m x 2 m, all free: squares of 1 m give 4 x 2 nodes; the 8 neighbours of each square are
  // joined: 6 across, 4 up, 6 diagonal = 16 edges, every one a single move.
  const OccupancyGrid grid(40, 20, 0.1, {0.0, 0.0}, Cell::kFree);
  const FreeSpace fs(grid);
  auto g = roadmap_from_map(fs, {1.0, 0});
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_EQ(g.value().nodes.size(), 8u);
  EXPECT_EQ(g.value().edges.size(), 16u);
  for (const RoadmapEdge& e : g.value().edges) {
    EXPECT_EQ(e.cost, 1);
    EXPECT_GT(e.length_m, 0.5);
    EXPECT_LT(e.length_m, 1.6);
  }
  for (const Vec2 p : g.value().nodes) EXPECT_TRUE(fs.is_free(p));
  EXPECT_EQ(commap::test::error_text(check_roadmap(g.value())), "");
}

TEST(RoadmapFromMap, AWallThroughASquareMakesTwoNodes) {
  // 4 m x 4 m, squares of 2.5 m: (0,0) is x < 2.5, y < 2.5. A wall at x = 1.5 from y = 0 to 2.5
  // splits that square into a left and a right node, which meet only through the square above.
  OccupancyGrid grid(40, 40, 0.1, {0.0, 0.0}, Cell::kFree);
  for (int r = 0; r < 25; ++r) grid.set({15, r}, Cell::kOccupied);
  const FreeSpace fs(grid);
  auto r = roadmap_from_map(fs, {2.5, 0});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RoadmapGraph& g = r.value();
  ASSERT_EQ(g.nodes.size(), 5u);
  const int left = node_in(g, 0.0, 1.5, 0.0, 2.5), right = node_in(g, 1.6, 2.5, 0.0, 2.5);
  const int right_low = node_in(g, 2.5, 4.0, 0.0, 2.5), up_left = node_in(g, 0.0, 2.5, 2.5, 4.0);
  const int up_right = node_in(g, 2.5, 4.0, 2.5, 4.0);
  ASSERT_TRUE(left >= 0 && right >= 0 && right_low >= 0 && up_left >= 0 && up_right >= 0);
  auto e = [](int a, int b) { return std::pair{std::min(a, b), std::max(a, b)}; };
  std::vector<std::pair<int, int>> want = {e(left, up_left),      e(right, up_left),   e(right, right_low),
                                           e(right, up_right),    e(right_low, up_right), e(up_left, up_right),
                                           e(up_left, right_low)};
  std::sort(want.begin(), want.end());
  EXPECT_EQ(edge_pairs(g), want);
  const MoveTable d(g);
  EXPECT_EQ(d(left, right), 2);  // round the wall's end, through the square above
}

TEST(RoadmapFromMap, RefusesBadOptions) {
  const OccupancyGrid grid(40, 20, 0.1, {0.0, 0.0}, Cell::kFree);
  const FreeSpace fs(grid);
  for (const double bad : {0.1, 60.0, -1.0})
    EXPECT_FALSE(roadmap_from_map(fs, {bad, 0}).ok());
  auto r = roadmap_from_map(fs, {1.0, 3});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no component 3"), std::string::npos) << r.error().message;
}

TEST(RoadmapFromMap, OfficeIsConnectedAndInFreeSpace) {
  auto env = load_environment("office");
  ASSERT_TRUE(env.ok()) << env.error().message;
  const FreeSpace fs(env.value().grid);
  auto r = roadmap_from_map(fs, {4.0, 0});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RoadmapGraph& g = r.value();
  EXPECT_GT(g.nodes.size(), 100u);
  EXPECT_EQ(commap::test::error_text(check_roadmap(g)), "");
  for (const Vec2 p : g.nodes) EXPECT_EQ(fs.component(p), 0);
  // Every edge joins places a robot drives between without a long detour: at most 3 squares.
  for (const RoadmapEdge& e : g.edges) EXPECT_LT(e.length_m, 3 * 4.0 * 1.5);
}

TEST(RoadmapFile, RoundTripsAndDefaults) {
  const std::string text =
      "# a square with a tail\n"
      "roadmap 1\n"
      "node 0 0 0\nnode 1 1 0   # comment\r\nnode 2 1 1\nnode 3 0 1\n\n"
      "edge 0 1\nedge 1 2 4\nedge 2 3 1 1.5\nedge 3 0\n"
      "link 0 2\nlink 1 3\n";
  auto r = parse_roadmap(text, "sq.roadmap");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RoadmapGraph& g = r.value();
  ASSERT_EQ(g.nodes.size(), 4u);
  ASSERT_EQ(g.edges.size(), 4u);
  EXPECT_EQ(g.edges[0].cost, 1);
  EXPECT_DOUBLE_EQ(g.edges[0].length_m, 1.0);  // the straight length by default
  EXPECT_EQ(g.edges[1].cost, 4);
  EXPECT_DOUBLE_EQ(g.edges[2].length_m, 1.5);
  EXPECT_EQ(g.links, (std::vector<Link>{{0, 2}, {1, 3}}));
  const MoveTable d(g);
  EXPECT_EQ(d(0, 2), 2);  // 0-3-2, not 0-1-2 (cost 5)
  EXPECT_EQ(d(1, 2), 3);  // 1-0-3-2 beats the direct edge of 4
  EXPECT_EQ(d.path(1, 2), (std::vector<int>{1, 0, 3, 2}));
  auto again = parse_roadmap(format_roadmap(g), "again");
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(edge_pairs(again.value()), edge_pairs(g));
  EXPECT_EQ(again.value().links, g.links);
}

TEST(RoadmapFile, BadInputIsNamed) {
  const std::string head = "roadmap 1\nnode 0 0 0\nnode 1 1 0\n";
  const std::pair<std::string, std::string> cases[] = {
      {"", "no 'roadmap 1' header"},
      {"# only a comment\n", "no 'roadmap 1' header"},
      {"roadmap 2\n", "unsupported roadmap version '2'"},
      {"graph 1\n", "expected the header"},
      {"roadmap 1\n", "no nodes"},
      {"roadmap 1\nnode 1 0 0\n", ":2: node: IDs go 0, 1, 2"},
      {"roadmap 1\nnode 0 0\n", ":2: node: expected 'node ID X Y'"},
      {"roadmap 1\nnode 0 nan 0\n", ":2: node 0: X and Y must be finite"},
      {"roadmap 1\nnode 0 1e6 0\n", ":2: node 0: X and Y must be finite"},
      {"roadmap 1\nnode -1 0 0\n", "is not a whole number"},
      {head + "edge 0 2\n", ":4: edge: 0 2: not nodes defined above (0..1)"},
      {head + "edge 0 0\n", ":4: edge: joins node 0 to itself"},
      {head + "edge 0 1 0\n", ":4: edge: COST '0' must be a whole number"},
      {head + "edge 0 1 1.5\n", ":4: edge: COST '1.5'"},
      {head + "edge 0 1 1 -2\n", ":4: edge: LENGTH '-2'"},
      {head + "edge 0 1\nedge 1 0\n", "edge 0 1 is given twice"},
      {head + "edge 0 1\nlink 0 1\nlink 1 0\n", "link 0 1 is given twice"},
      {head + "edge 0 1\nlink 0\n", ":5: link: expected 'link A B'"},
      {head + "edge 0 1\nlink 1 1\n", ":5: link: joins node 1 to itself"},
      {head + "wall 0 1\n", ":4: unknown line 'wall'"},
      {head, "not connected"},
      {head + "edge 0 1 # ok\n\x01\n", ":5: byte 1 is not printable ASCII"},
      {head + std::string(300, 'x') + "\n", ":4: line longer than 256 bytes"},
  };
  for (const auto& [text, want] : cases) {
    auto r = parse_roadmap(text, "g.roadmap");
    ASSERT_FALSE(r.ok()) << "accepted: " << text;
    EXPECT_EQ(r.error().message.rfind("g.roadmap", 0), 0u) << r.error().message;
    EXPECT_NE(r.error().message.find(want), std::string::npos) << "want '" << want << "' in: " << r.error().message;
  }
  EXPECT_FALSE(parse_roadmap(std::string(kMaxRoadmapFileBytes + 1, '#'), "big").ok());
  auto missing = load_roadmap("no/such/file.roadmap");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("no/such/file.roadmap"), std::string::npos);
}

TEST(Radiomap, PairsWithinTheRange) {
  RoadmapGraph g;
  g.nodes = {{0, 0}, {3, 0}, {0, 4}, {10, 0}};
  auto r = radiomap_within(g, 5.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value(), (std::vector<Link>{{0, 1}, {0, 2}, {1, 2}}));  // 3, 4 and 5 m; the far node none
  EXPECT_EQ(radiomap_within(g, 100.0).value().size(), 6u);
  EXPECT_FALSE(radiomap_within(g, 0.0).ok());
  auto capped = radiomap_within(g, 100.0, 5);
  ASSERT_FALSE(capped.ok());
  EXPECT_NE(capped.error().message.find("more than 5 links"), std::string::npos);
}

TEST(MoveTable, MatchesFloydWarshallOnRandomGraphs) {
  SplitMix64 rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + static_cast<int>(rng.next() % 25);
    RoadmapGraph g;
    for (int i = 0; i < n; ++i) g.nodes.push_back({static_cast<double>(i), 0.0});
    for (int i = 1; i < n; ++i) g.edges.push_back({static_cast<int>(rng.next() % static_cast<std::uint64_t>(i)), i, 1 + static_cast<int>(rng.next() % 4), 1.0});
    for (int e = 0; e < n; ++e) {
      const int a = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n)), b = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n));
      if (a != b) g.edges.push_back({a, b, 1 + static_cast<int>(rng.next() % 4), 1.0});
    }
    std::vector<long> fw(static_cast<std::size_t>(n * n), 1 << 20);
    for (int i = 0; i < n; ++i) fw[static_cast<std::size_t>(i * n + i)] = 0;
    for (const RoadmapEdge& e : g.edges) {
      auto& x = fw[static_cast<std::size_t>(e.a * n + e.b)];
      x = std::min<long>(x, e.cost);
      fw[static_cast<std::size_t>(e.b * n + e.a)] = x;
    }
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          fw[static_cast<std::size_t>(i * n + j)] = std::min(fw[static_cast<std::size_t>(i * n + j)], fw[static_cast<std::size_t>(i * n + k)] + fw[static_cast<std::size_t>(k * n + j)]);
    const MoveTable d(g);
    ASSERT_TRUE(d.connected());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        ASSERT_EQ(d(i, j), fw[static_cast<std::size_t>(i * n + j)]);
        const std::vector<int> p = d.path(i, j);
        ASSERT_EQ(p.front(), i);
        ASSERT_EQ(p.back(), j);
      }
  }
}

}  // namespace
}  // namespace commap::planning
