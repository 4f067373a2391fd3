// Tests of the FCL geometry (planning/geometry.hpp): the merged rectangles cover exactly the
// occupied cells, hand-made layouts give the known answers, and on random maps FCL and the grid
// view agree on sight, walls, clearance and footprint. Queries never allocate.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planning/geometry.hpp"
#include "tests/planning/geometry_test_maps.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

using testmaps::fill;

TEST(MergeOccupiedCells, CoverExactlyWithoutOverlap) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const OccupancyGrid g = testmaps::random_map(seed, 70, 50, 0.1, {1.0, -3.0});
    const std::vector<Rect> rects = merge_occupied_cells(g);
    std::vector<int> cover(g.cells().size(), 0);
    for (const Rect& r : rects) {
      const int c0 = static_cast<int>(std::lround((r.x0 - 1.0) / 0.1));
      const int c1 = static_cast<int>(std::lround((r.x1 - 1.0) / 0.1));
      const int r0 = static_cast<int>(std::lround((r.y0 + 3.0) / 0.1));
      const int r1 = static_cast<int>(std::lround((r.y1 + 3.0) / 0.1));
      ASSERT_LT(c0, c1);
      ASSERT_LT(r0, r1);
      for (int y = r0; y < r1; ++y)
        for (int x = c0; x < c1; ++x) ++cover[g.index({x, y})];
    }
    std::size_t occupied = 0;
    for (std::size_t i = 0; i < cover.size(); ++i) {
      const bool occ = g.cells()[i] == Cell::kOccupied;
      occupied += occ;
      ASSERT_EQ(cover[i], occ ? 1 : 0) << "cell " << i;
    }
    EXPECT_LT(rects.size(), occupied);  // merging did merge
  }
}

TEST(MergeOccupiedCells, BlockAndLShape) {
  OccupancyGrid g(20, 20, 0.5, {0, 0}, Cell::kFree);
  fill(g, 2, 2, 6, 9);
  EXPECT_EQ(merge_occupied_cells(g).size(), 1u);
  fill(g, 6, 2, 10, 4);  // widens rows 2-3: an L of two rectangles
  EXPECT_EQ(merge_occupied_cells(g).size(), 2u);
}

// 10 m x 6 m at 0.1 m: a one-cell wall at x = 5.0-5.1 with a door at y = 2.0-3.0.
OccupancyGrid walled_room() {
  OccupancyGrid g(100, 60, 0.1, {0, 0}, Cell::kFree);
  fill(g, 50, 0, 51, 20);
  fill(g, 50, 30, 51, 60);
  return g;
}

TEST(Geometry, HandMadeLayout) {
  const OccupancyGrid g = walled_room();
  const Geometry geo(g);
  EXPECT_EQ(geo.rects().size(), 2u);
  EXPECT_FALSE(geo.line_of_sight({1.03, 1.02}, {8.97, 1.21}));
  EXPECT_EQ(geo.wall_count({1.03, 1.02}, {8.97, 1.21}), 1);
  EXPECT_TRUE(geo.line_of_sight({1.03, 2.51}, {8.97, 2.47}));
  EXPECT_EQ(geo.wall_count({1.03, 2.51}, {8.97, 2.47}), 0);
  // Through the wall above the door and out of the map at the top: two walls.
  EXPECT_EQ(geo.wall_count({3.0, 3.5}, {7.0, 7.5}), 2);
  EXPECT_EQ(grid_wall_count(g, {3.0, 3.5}, {7.0, 7.5}), 2);
  EXPECT_NEAR(geo.clearance({4.5, 1.0}), 0.5, 1e-12);
  EXPECT_NEAR(geo.clearance({5.3, 2.2}), std::hypot(0.2, 0.2), 1e-12);
  EXPECT_NEAR(geo.clearance({0.3, 4.0}), 0.3, 1e-12);
  EXPECT_EQ(geo.clearance({5.05, 1.0}), 0.0);
  EXPECT_TRUE(geo.footprint_free({4.8, 1.0}));
  EXPECT_FALSE(geo.footprint_free({4.85, 1.0}));
  EXPECT_TRUE(geo.footprint_free({5.05, 2.5}));
  EXPECT_FALSE(geo.footprint_free({0.1, 3.0}));  // the map's edge
}

TEST(Geometry, ThickAndMultipleWalls) {
  OccupancyGrid g(100, 60, 0.1, {0, 0}, Cell::kFree);
  fill(g, 20, 0, 21, 60);
  fill(g, 60, 0, 66, 60);
  fill(g, 66, 10, 70, 50);  // touches the thick wall: still the same wall along a segment
  const Geometry geo(g);
  EXPECT_EQ(geo.wall_count({0.55, 3.03}, {9.55, 2.91}), 2);
  EXPECT_EQ(geo.wall_count({6.25, 3.03}, {9.55, 2.91}), 1);
}

TEST(Geometry, ExactCornerTouchBlocksSightButIsNoWall) {
  OccupancyGrid g(20, 20, 0.25, {0, 0}, Cell::kFree);
  g.set({8, 8}, Cell::kOccupied);
  g.set({9, 9}, Cell::kOccupied);
  const Geometry geo(g);
  const SegmentCrossing s = geo.segment_crossing({1.625, 2.875}, {2.875, 1.625});
  EXPECT_FALSE(s.line_of_sight);
  EXPECT_EQ(s.walls, 0);
  EXPECT_EQ(geo.wall_count({1.625, 1.625}, {2.875, 2.875}), 1);
}

TEST(Geometry, EmptyMapAndUnusablePoints) {
  const OccupancyGrid g(50, 50, 0.1, {0, 0}, Cell::kFree);
  const Geometry geo(g);
  EXPECT_TRUE(geo.rects().empty());
  EXPECT_TRUE(geo.line_of_sight({0.5, 0.5}, {4.5, 4.5}));
  EXPECT_NEAR(geo.clearance({2.0, 1.0}), 1.0, 1e-12);
  EXPECT_FALSE(geo.segment_crossing({std::nan(""), 0.5}, {1, 1}).valid);
  EXPECT_FALSE(geo.line_of_sight({0.5, 0.5}, {INFINITY, 1}));
}

TEST(Geometry, AgreesWithTheGridOnRandomMaps) {
  std::mt19937_64 rng(11);
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const OccupancyGrid g = testmaps::random_map(seed, 80, 60, 0.1, {-2.0, 1.5});
    // The ray through the tree on some maps, the broadphase with short or long pieces on others:
    // the answer must not depend on the method.
    GeometryOptions options;
    if (seed % 3 != 0) {
      options.segments = GeometryOptions::Segments::kBroadphaseChunks;
      options.chunk_length_m = seed % 3 == 1 ? 0.3 : 5.0;
    }
    const Geometry geo(g, options);
    std::uniform_real_distribution<double> ux(-2.0, 6.0), uy(1.5, 7.5);
    for (int k = 0; k < 300; ++k) {
      const Vec2 a{ux(rng), uy(rng)}, b{ux(rng), uy(rng)};
      const SegmentCrossing f = geo.segment_crossing(a, b);
      const SegmentCrossing r = grid_segment_crossing(g, a, b);
      ASSERT_TRUE(f.valid);
      ASSERT_EQ(f.line_of_sight, r.line_of_sight) << "seed " << seed << " pair " << k;
      ASSERT_EQ(f.walls, r.walls) << "seed " << seed << " pair " << k;
      ASSERT_EQ(geo.line_of_sight(a, b), r.line_of_sight);
      ASSERT_EQ(geo.wall_count(b, a), r.walls);
      ASSERT_NEAR(geo.clearance(a), grid_clearance(g, a, 100.0), 1e-12);
      ASSERT_EQ(geo.footprint_free(a), grid_footprint_free(g, a));
    }
    // Segments that leave the map.
    std::uniform_real_distribution<double> wide(-10.0, 15.0);
    for (int k = 0; k < 100; ++k) {
      const Vec2 a{ux(rng), uy(rng)}, b{wide(rng), wide(rng)};
      ASSERT_EQ(geo.wall_count(a, b), grid_wall_count(g, a, b)) << "seed " << seed << " pair " << k;
    }
  }
}

TEST(Geometry, QueriesDoNotAllocate) {
  const OccupancyGrid g = testmaps::random_map(5);
  const Geometry geo(g);
  GeometryOptions chunked;
  chunked.segments = GeometryOptions::Segments::kBroadphaseChunks;
  const Geometry geo2(g, chunked);
  struct Sums {
    int walls = 0, sight = 0, free = 0;
    double c = 0;
  };
  auto run = [&] {
    Sums s;
    for (int k = 0; k < 200; ++k) {
      const Vec2 a{0.05 + 0.03 * k, 0.2}, b{7.9 - 0.02 * k, 5.8};
      s.walls += geo.wall_count(a, b) + geo2.wall_count(a, b);
      s.sight += geo.line_of_sight(a, b) + geo2.line_of_sight(a, b);
      // Short segments too: the long diagonals above all cross a wall on this map.
      const Vec2 near = a + Vec2{0.05, 0.02};
      s.sight += geo.line_of_sight(a, near) + geo2.line_of_sight(a, near);
      s.c += geo.clearance(a);
      s.free += geo.footprint_free(b);
    }
    return s;
  };
  // The same queries outside the tripwire give the reference: under it they must agree (the
  // answers, not only the absence of allocation, are checked).
  const Sums ref = run();
  Sums got;
  {
    commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
    got = run();
    EXPECT_EQ(wire.violations(), 0u);
  }
  EXPECT_GT(got.walls, 0);
  EXPECT_GT(got.c, 0.0);
  EXPECT_EQ(got.walls, ref.walls);
  EXPECT_EQ(got.sight, ref.sight);
  EXPECT_EQ(got.free, ref.free);
  EXPECT_EQ(got.c, ref.c);
  // Both kinds of answer occur on this map, so the sums say something.
  EXPECT_GT(got.sight, 0);
  EXPECT_LT(got.sight, 800);
  EXPECT_GT(got.free, 0);
}

}  // namespace
}  // namespace commap::planning
