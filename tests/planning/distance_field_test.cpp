// Tests of the distance field: exact equality with a textbook Dijkstra (std::priority_queue) on
// random grids, hand-made layouts with known answers, unreachable cells, no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <queue>
#include <random>
#include <vector>

#include "planning/distance_field.hpp"
#include "planning/grid_ray.hpp"
#include "planning/map_loader.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

constexpr std::uint32_t kS = DistanceField::kCosts8.straight, kD = DistanceField::kCosts8.diagonal;

// The same graph written the plain way, from its definition: a move to another cell within the
// neighbourhood is allowed when every cell the segment between the two centres passes through
// (grid_ray's exact traversal) is in the free space; it costs its length in the field's units.
std::vector<std::uint64_t> textbook_dijkstra(const FreeSpace& fs, CellIndex src, Connectivity conn) {
  const DistanceField::MoveCosts costs = conn == Connectivity::k16 ? DistanceField::kCosts16 : DistanceField::kCosts8;
  struct Move { int dc, dr; std::uint64_t cost; };
  std::vector<Move> moves;
  for (int dr = -2; dr <= 2; ++dr) {
    for (int dc = -2; dc <= 2; ++dc) {
      const int a = std::abs(dc), b = std::abs(dr);
      if (a + b == 1) moves.push_back({dc, dr, costs.straight});
      else if (a == 1 && b == 1) moves.push_back({dc, dr, costs.diagonal});
      else if (conn == Connectivity::k16 && a + b == 3) moves.push_back({dc, dr, costs.knight});
    }
  }
  // In cell units (origin 0, 1 cell per unit), where centres are exact binary fractions and a
  // diagonal passes exactly through the corner (visiting both side cells).
  auto allowed = [&](CellIndex from, const Move& m) {
    return traverse_segment(Vec2{0.0, 0.0}, 1.0, Vec2{from.col + 0.5, from.row + 0.5},
                            Vec2{from.col + m.dc + 0.5, from.row + m.dr + 0.5},
                            [&](CellIndex c) { return fs.is_free(c); });
  };
  const std::uint64_t inf = std::numeric_limits<std::uint64_t>::max();
  std::vector<std::uint64_t> dist(static_cast<std::size_t>(fs.width()) * static_cast<std::size_t>(fs.height()), inf);
  using Item = std::pair<std::uint64_t, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
  dist[fs.index(src)] = 0;
  pq.push({0, fs.index(src)});
  while (!pq.empty()) {
    auto [d, i] = pq.top();
    pq.pop();
    if (d != dist[i]) continue;
    const CellIndex here{static_cast<int>(i % static_cast<std::size_t>(fs.width())), static_cast<int>(i / static_cast<std::size_t>(fs.width()))};
    for (const Move& m : moves) {
      if (!allowed(here, m)) continue;
      const std::size_t n = fs.index({here.col + m.dc, here.row + m.dr});
      if (d + m.cost < dist[n]) {
        dist[n] = d + m.cost;
        pq.push({dist[n], n});
      }
    }
  }
  return dist;
}

TEST(DistanceField, EqualsTextbookDijkstraOnRandomGrids) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 30; ++trial) {
    const int w = 10 + static_cast<int>(rng() % 70), h = 10 + static_cast<int>(rng() % 50);
    OccupancyGrid g(w, h, 0.1, {0, 0}, Cell::kFree);
    const unsigned density = 5 + rng() % 35;
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c)
        if (rng() % 100 < density) g.set({c, r}, Cell::kOccupied);
    // Radius 0 keeps the random obstacles' narrow gaps (many corner cases); a real radius once in a while.
    FreeSpace fs(g, trial % 5 == 0 ? 0.18 : 0.0);
    const Connectivity conn = trial % 2 == 0 ? Connectivity::k16 : Connectivity::k8;
    DistanceField field(fs, conn);
    std::mt19937_64 pick(trial);
    for (int s = 0; s < 3; ++s) {
      const auto p = fs.sample(pick);
      if (!p) break;
      const CellIndex src = fs.cell_of(*p);
      ASSERT_TRUE(field.compute(src));
      const auto want = textbook_dijkstra(fs, src, conn);
      std::size_t reached = 0;
      for (int r = 0; r < h; ++r) {
        for (int c = 0; c < w; ++c) {
          const std::uint64_t wv = want[fs.index({c, r})];
          if (wv == std::numeric_limits<std::uint64_t>::max()) {
            ASSERT_EQ(field.cost({c, r}), DistanceField::kUnreached) << c << "," << r;
            ASSERT_TRUE(std::isinf(field.distance(CellIndex{c, r})));
          } else {
            ++reached;
            ASSERT_EQ(field.cost({c, r}), wv) << "trial " << trial << " cell " << c << "," << r;
            // Reachable exactly when in the source's component.
            ASSERT_EQ(fs.component(CellIndex{c, r}), fs.component(src));
          }
        }
      }
      EXPECT_EQ(field.reached_cells(), reached);
      EXPECT_EQ(reached, fs.component_cells(fs.component(src)));
    }
  }
}

TEST(DistanceField, StraightCorridor) {
  // One row of free cells (radius 0): the distance from the end is k cells exactly.
  OccupancyGrid g(50, 3, 0.1, {0, 0}, Cell::kOccupied);
  for (int c = 0; c < 50; ++c) g.set({c, 1}, Cell::kFree);
  FreeSpace fs(g, 0.0);
  DistanceField field(fs, Connectivity::k8);
  ASSERT_TRUE(field.compute(CellIndex{0, 1}));
  for (int c = 0; c < 50; ++c) {
    EXPECT_EQ(field.cost({c, 1}), kS * static_cast<std::uint32_t>(c));
    EXPECT_NEAR(field.distance(CellIndex{c, 1}), 0.1 * c, 1e-12);
  }
  EXPECT_TRUE(std::isinf(field.distance(CellIndex{5, 0})));  // a wall
  EXPECT_TRUE(std::isinf(field.distance(CellIndex{-1, 1})));  // off the map
}

TEST(DistanceField, OpenRoomGivesOctileDistances) {
  FreeSpace fs(OccupancyGrid(40, 30, 0.05, {0, 0}, Cell::kFree), 0.0);
  DistanceField field(fs, Connectivity::k8);
  ASSERT_TRUE(field.compute(CellIndex{7, 4}));
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 40; ++c) {
      const std::uint32_t dx = static_cast<std::uint32_t>(std::abs(c - 7)), dy = static_cast<std::uint32_t>(std::abs(r - 4));
      ASSERT_EQ(field.cost({c, r}), kD * std::min(dx, dy) + kS * (std::max(dx, dy) - std::min(dx, dy)));
    }
  }
  // A diagonal distance in metres is 99/70 / sqrt 2 - 1 = 5.102e-5 (relative) longer than Euclid's.
  const double euclid = 20 * std::sqrt(2.0) * 0.05;
  EXPECT_GT(field.distance(CellIndex{27, 24}), euclid);
  EXPECT_LT(field.distance(CellIndex{27, 24}), euclid * (1 + 5.11e-5));
}

TEST(DistanceField, SixteenConnectedIsNearEuclideanInTheOpen) {
  FreeSpace fs(OccupancyGrid(61, 61, 0.1, {0, 0}, Cell::kFree), 0.0);
  DistanceField field(fs);  // 16-connected by default
  ASSERT_EQ(field.connectivity(), Connectivity::k16);
  ASSERT_TRUE(field.compute(CellIndex{30, 30}));
  // By hand: a knight's move; two; knight + straight; diagonal + straight... the cheapest mix.
  EXPECT_EQ(field.cost({32, 31}), 313u);
  EXPECT_EQ(field.cost({34, 32}), 626u);
  EXPECT_EQ(field.cost({33, 31}), 313u + 140u);
  EXPECT_EQ(field.cost({31, 31}), 198u);
  EXPECT_EQ(field.cost({35, 30}), 700u);
  EXPECT_NEAR(field.distance(CellIndex{40, 30}), 1.0, 1e-12);
  // Everywhere within 2.76 % of the Euclidean distance (the worst direction lies between the
  // straight and the knight's move, 13.3 degrees off both: 1 / cos 13.3 deg - 1 = 2.75 %), and
  // never shorter (up to the 1.6e-4 of the integer costs).
  double worst = 0.0;
  for (int r = 0; r < 61; ++r) {
    for (int c = 0; c < 61; ++c) {
      if (c == 30 && r == 30) continue;
      const double euclid = 0.1 * std::hypot(c - 30, r - 30);
      const double ratio = field.distance(CellIndex{c, r}) / euclid;
      ASSERT_GT(ratio, 1.0 - 1.6e-4) << c << "," << r;
      worst = std::max(worst, ratio - 1.0);
    }
  }
  EXPECT_LT(worst, 0.0276);
  EXPECT_GT(worst, 0.02);  // and 8-connected is much worse:
  DistanceField eight(fs, Connectivity::k8);
  ASSERT_TRUE(eight.compute(CellIndex{30, 30}));
  EXPECT_GT(eight.distance(CellIndex{60, 42}) / (0.1 * std::hypot(30, 12)), 1.07);
}

TEST(DistanceField, KnightMovesDoNotJumpWalls) {
  // A wall one cell thick between two halves, with a one-cell gap (radius 0): a knight's move
  // across the wall is never taken.
  OccupancyGrid g(9, 9, 0.1, {0, 0}, Cell::kFree);
  for (int r = 0; r < 8; ++r) g.set({4, r}, Cell::kOccupied);
  FreeSpace fs(g, 0.0);
  DistanceField field(fs);
  ASSERT_TRUE(field.compute(CellIndex{3, 0}));
  // (3,0) -> (5,1) would be a knight's move through the wall; the way round is via (4,8).
  const auto want = textbook_dijkstra(fs, {3, 0}, Connectivity::k16);
  EXPECT_EQ(field.cost({5, 1}), want[fs.index({5, 1})]);
  EXPECT_GT(field.cost({5, 1}), 16u * 140u);
}

TEST(DistanceField, AroundAWall) {
  // 21 x 21 room, wall on column 10 from row 0 to 17, gap at rows 18..20. From (5,5) to (15,5):
  // octile to (9,18) = 4 diagonals + 9 straights = 1026, then (10,18), (11,18) = +140 (the wall's
  // end cannot be cut diagonally), then octile (11,18)-(15,5) = 1026: 2192 in all.
  OccupancyGrid g(21, 21, 0.1, {0, 0}, Cell::kFree);
  for (int r = 0; r <= 17; ++r) g.set({10, r}, Cell::kOccupied);
  FreeSpace fs(g, 0.0);
  DistanceField field(fs, Connectivity::k8);
  ASSERT_TRUE(field.compute(Vec2{0.55, 0.55}));
  EXPECT_EQ(field.cost({15, 5}), 2192u);
  EXPECT_NEAR(field.distance(Vec2{1.55, 0.55}), 2192 * 0.1 / 70, 1e-12);
  EXPECT_EQ(field.cost({10, 18}), 1096u);
  EXPECT_EQ(field.cost({10, 17}), DistanceField::kUnreached);
}

TEST(DistanceField, UnreachableAndInvalidSources) {
  OccupancyGrid g(30, 10, 0.1, {0, 0}, Cell::kFree);
  for (int r = 0; r < 10; ++r) g.set({15, r}, Cell::kOccupied);
  FreeSpace fs(g, 0.0);
  DistanceField field(fs);
  Path path;
  EXPECT_EQ(field.path_to_source({0.5, 0.5}, path), PathStatus::kNoField);
  ASSERT_TRUE(field.compute(CellIndex{2, 2}));
  EXPECT_TRUE(std::isinf(field.distance(CellIndex{20, 2})));
  EXPECT_EQ(field.cost({20, 2}), DistanceField::kUnreached);
  EXPECT_EQ(field.path_to_source({2.05, 0.25}, path), PathStatus::kUnreachable);
  EXPECT_EQ(field.path_to_source({1.55, 0.25}, path), PathStatus::kStartNotFree);  // the wall
  EXPECT_EQ(field.reached_cells(), 15u * 10u);
  // A source in the wall or off the map: no field at all.
  EXPECT_FALSE(field.compute(CellIndex{15, 3}));
  EXPECT_FALSE(field.valid());
  EXPECT_TRUE(std::isinf(field.distance(CellIndex{2, 2})));
  EXPECT_FALSE(field.compute(Vec2{-1.0, 0.5}));
  EXPECT_EQ(field.path_to_source({0.5, 0.5}, path), PathStatus::kNoField);
}

TEST(DistanceField, EmptyAndAllWallGridsHaveNoField) {
  FreeSpace empty{OccupancyGrid()};
  DistanceField a(empty);
  EXPECT_FALSE(a.compute(CellIndex{0, 0}));
  OccupancyGrid walls(7, 5, 0.1, {0, 0}, Cell::kOccupied);
  FreeSpace none(walls);
  DistanceField b(none);
  EXPECT_FALSE(b.compute(Vec2{0.35, 0.25}));
  Path p;
  EXPECT_EQ(b.path_to_source({0.35, 0.25}, p), PathStatus::kNoField);
}

// start() settles only as far as each path asks; every path must be the one compute() gives
// (the same waypoints, bit for bit), from any start, in any order, on random grids with
// unreachable parts, and a path to a goal nearby must settle fewer cells than the whole field.
TEST(DistanceField, ASettledOnDemandFieldGivesTheComputedFieldsPaths) {
  std::mt19937 rng(11);
  std::size_t lazy_cells = 0, full_cells = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 20 + static_cast<int>(rng() % 80), h = 20 + static_cast<int>(rng() % 60);
    OccupancyGrid g(w, h, 0.1, {0, 0}, Cell::kFree);
    const unsigned density = 3 + rng() % 30;
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c)
        if (rng() % 100 < density) g.set({c, r}, Cell::kOccupied);
    FreeSpace fs(g, trial % 4 == 0 ? 0.18 : 0.0);
    const Connectivity conn = trial % 2 == 0 ? Connectivity::k16 : Connectivity::k8;
    DistanceField full(fs, conn), lazy(fs, conn);
    std::mt19937_64 pick(static_cast<std::uint64_t>(trial));
    const auto src = fs.sample(pick);
    if (!src) continue;
    ASSERT_TRUE(full.compute(*src));
    ASSERT_TRUE(lazy.start(*src));
    EXPECT_EQ(lazy.reached_cells(), 0u);
    for (int k = 0; k < 12; ++k) {
      // Starts anywhere in the grid: free or not, reachable or not, near the source or far.
      const Vec2 from{(static_cast<double>(rng() % 1000) / 1000.0) * w * 0.1,
                      (static_cast<double>(rng() % 1000) / 1000.0) * h * 0.1};
      Path a, b;
      const PathStatus sa = full.path_to_source(from, a), sb = lazy.path_to_source(from, b);
      ASSERT_EQ(sa, sb) << "trial " << trial << " from " << from.x << "," << from.y;
      ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
      for (std::size_t i = 0; i < a.waypoints.size(); ++i) {
        ASSERT_EQ(a.waypoints[i].x, b.waypoints[i].x);
        ASSERT_EQ(a.waypoints[i].y, b.waypoints[i].y);
      }
    }
    // A goal one cell from the source settles a handful of cells, not the field.
    DistanceField near(fs, conn);
    ASSERT_TRUE(near.start(*src));
    Path p;
    (void)near.path_to_source({src->x + 0.1, src->y}, p);
    lazy_cells += near.reached_cells();
    full_cells += full.reached_cells();
  }
  EXPECT_GT(full_cells, 0u);
  EXPECT_LT(lazy_cells * 20, full_cells) << lazy_cells << " of " << full_cells << " cells settled";
}

TEST(DistanceField, ComputeAndPathsNeverAllocate) {
  OccupancyGrid g(120, 80, 0.1, {0, 0}, Cell::kFree);
  for (int r = 0; r < 60; ++r) g.set({40, r}, Cell::kOccupied);
  for (int r = 20; r < 80; ++r) g.set({80, r}, Cell::kOccupied);
  FreeSpace fs(g);
  DistanceField field(fs);
  Path path;
  std::mt19937_64 rng(2);
  commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(field.compute(*fs.sample(rng, 0)));
    for (int k = 0; k < 20; ++k) {
      ASSERT_EQ(field.path_to_source(*fs.sample(rng, 0), path), PathStatus::kOk);
      ASSERT_EQ(field.path_from_source(*fs.sample(rng, 0), path), PathStatus::kOk);
    }
    ASSERT_TRUE(field.start(*fs.sample(rng, 0)));  // settled by the paths
    for (int k = 0; k < 20; ++k) ASSERT_EQ(field.path_to_source(*fs.sample(rng, 0), path), PathStatus::kOk);
  }
  EXPECT_EQ(wire.violations(), 0u);
}

TEST(DistanceField, RealMapFieldCoversTheSourcesComponent) {
  if (!std::filesystem::exists("../shared/maps/willow-full.yaml")) GTEST_SKIP() << "../shared/maps is absent: real-map test skipped";
  auto m = load_map("../shared/maps/willow-full.yaml");
  ASSERT_TRUE(m.ok()) << m.error().message;
  FreeSpace fs(m.value().grid);
  DistanceField field(fs);
  std::mt19937_64 rng(4);
  const Vec2 src = *fs.sample(rng, 0);
  ASSERT_TRUE(field.compute(src));
  EXPECT_EQ(field.reached_cells(), fs.component_cells(0));
  const auto want = textbook_dijkstra(fs, fs.cell_of(src), Connectivity::k16);
  for (int r = 0; r < fs.height(); ++r)
    for (int c = 0; c < fs.width(); ++c)
      if (want[fs.index({c, r})] != std::numeric_limits<std::uint64_t>::max()) {
        ASSERT_EQ(field.cost({c, r}), want[fs.index({c, r})]);
      }
}

// A map the loader accepts (up to 2^26 cells) can hold more free cells than 32-bit costs allow:
// the constructor threw from inside Node::create, uncaught. check() and create() say so instead.
TEST(DistanceField, AFreeSpaceTooLargeForItsCostsIsAnErrorNamingItsSize) {
  const OccupancyGrid grid(4000, 4000, 1.0, {0, 0}, Cell::kFree);
  const FreeSpace fs(grid, 0.0);
  ASSERT_GT(fs.free_cells(), 13'720'000u);
  const Status st = DistanceField::check(fs);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("the map's free space of " + std::to_string(fs.free_cells()) + " cells is more than the"),
            std::string::npos)
      << st.error().message;
  const auto field = DistanceField::create(fs);
  ASSERT_FALSE(field);
  EXPECT_EQ(field.error().message, st.error().message);
  // 8-connected costs are smaller: the same free space fits them.
  EXPECT_TRUE(DistanceField::check(fs, Connectivity::k8));
  const OccupancyGrid small(50, 50, 0.1, {0, 0}, Cell::kFree);
  const FreeSpace small_fs(small);
  const auto ok = DistanceField::create(small_fs);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_TRUE(ok.value()->compute(Vec2{2.5, 2.5}));
}

// The constructor's precondition is check(): a caller that skipped it on a map from outside has
// broken an invariant, and the field aborts with check()'s message rather than wrap its costs.
TEST(DistanceFieldDeathTest, TheConstructorRefusesAFreeSpaceCheckWouldRefuse) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const OccupancyGrid grid(4000, 4000, 1.0, {0, 0}, Cell::kFree);
  const FreeSpace fs(grid, 0.0);
  EXPECT_DEATH(DistanceField field(fs), "DistanceField: the map's free space of [0-9]+ cells is more than the");
}

}  // namespace
}  // namespace commap::planning
