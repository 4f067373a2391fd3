// Tests of the grid view of the geometry (planning/wall_count.hpp): hand-made layouts with known
// answers, random maps against dense sampling and exact per-cell clipping, and no allocation.
#include <gtest/gtest.h>

#include <random>

#include "planning/wall_count.hpp"
#include "tests/planning/geometry_test_maps.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

using testmaps::fill;

// 10 m x 6 m at 0.1 m, free, with a wall of one cell at x = 5.0-5.1 and a door at y = 2.0-3.0.
OccupancyGrid walled_room() {
  OccupancyGrid g(100, 60, 0.1, {0, 0}, Cell::kFree);
  fill(g, 50, 0, 51, 20);
  fill(g, 50, 30, 51, 60);
  return g;
}

TEST(GridWalls, OneThinWall) {
  const OccupancyGrid g = walled_room();
  const SegmentCrossing s = grid_segment_crossing(g, {1.03, 1.02}, {8.97, 1.21});
  EXPECT_TRUE(s.valid);
  EXPECT_FALSE(s.line_of_sight);
  EXPECT_EQ(s.walls, 1);
  EXPECT_EQ(grid_wall_count(g, {8.97, 1.21}, {1.03, 1.02}), 1);
}

TEST(GridWalls, ThroughTheDoorThereIsSight) {
  const OccupancyGrid g = walled_room();
  EXPECT_TRUE(grid_line_of_sight(g, {1.03, 2.51}, {8.97, 2.47}));
  EXPECT_EQ(grid_wall_count(g, {1.03, 2.51}, {8.97, 2.47}), 0);
}

TEST(GridWalls, TwoWallsAndAThickOne) {
  OccupancyGrid g(100, 60, 0.1, {0, 0}, Cell::kFree);
  fill(g, 20, 0, 21, 60);  // thin
  fill(g, 60, 0, 66, 60);  // 0.6 m thick: still one wall
  EXPECT_EQ(grid_wall_count(g, {0.55, 3.03}, {9.55, 2.91}), 2);
  EXPECT_EQ(grid_wall_count(g, {3.05, 3.03}, {9.55, 2.91}), 1);
  // Starting inside a wall counts that wall.
  EXPECT_EQ(grid_wall_count(g, {6.25, 3.03}, {9.55, 2.91}), 1);
}

TEST(GridWalls, DiagonalStaircaseIsOneWall) {
  OccupancyGrid g(60, 60, 0.1, {0, 0}, Cell::kFree);
  for (int i = 10; i < 50; ++i) g.set({i, i}, Cell::kOccupied);  // cells touching at corners
  const SegmentCrossing s = grid_segment_crossing(g, {1.0, 3.03}, {3.03, 1.0});
  EXPECT_FALSE(s.line_of_sight);
  EXPECT_EQ(s.walls, 1);
}

TEST(GridWalls, ExactCornerTouchBlocksSightButIsNoWall) {
  // 0.25 m cells so that the corner at (2.25, 2.25) is exact in binary.
  OccupancyGrid g(20, 20, 0.25, {0, 0}, Cell::kFree);
  g.set({8, 8}, Cell::kOccupied);
  g.set({9, 9}, Cell::kOccupied);
  // Anti-diagonal through the corner shared by (8,8) and (9,9), between them.
  const SegmentCrossing s = grid_segment_crossing(g, {1.625, 2.875}, {2.875, 1.625});
  EXPECT_FALSE(s.line_of_sight);
  EXPECT_EQ(s.walls, 0);
  // Along the main diagonal through both cells' interiors and their shared corner: one wall.
  EXPECT_EQ(grid_wall_count(g, {1.625, 1.625}, {2.875, 2.875}), 1);
}

TEST(GridWalls, UnknownIsNoObstacleAndOutsideIsOne) {
  OccupancyGrid g(100, 60, 0.1, {0, 0}, Cell::kFree);
  fill(g, 40, 0, 60, 60, Cell::kUnknown);
  EXPECT_TRUE(grid_line_of_sight(g, {1.03, 3.0}, {8.97, 3.1}));
  // Leaving the map: the outside is one wall, however far it goes.
  const SegmentCrossing s = grid_segment_crossing(g, {9.53, 3.02}, {25.1, 3.9});
  EXPECT_FALSE(s.line_of_sight);
  EXPECT_EQ(s.walls, 1);
}

TEST(GridWalls, UnusablePointsAreInvalid) {
  const OccupancyGrid g = walled_room();
  const SegmentCrossing s = grid_segment_crossing(g, {std::nan(""), 1.0}, {2.0, 2.0});
  EXPECT_FALSE(s.valid);
  EXPECT_FALSE(s.line_of_sight);
  EXPECT_EQ(s.walls, 0);
}

TEST(GridWalls, RandomMapsAgreeWithExactClippingAndDenseSampling) {
  std::mt19937_64 rng(7);
  int sampled_equal = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const OccupancyGrid g = testmaps::random_map(seed, 80, 60, 0.1, {-2.0, 1.5});
    std::uniform_real_distribution<double> ux(-2.0, 6.0), uy(1.5, 7.5);
    for (int k = 0; k < 200; ++k) {
      const Vec2 a{ux(rng), uy(rng)}, b{ux(rng), uy(rng)};
      const SegmentCrossing s = grid_segment_crossing(g, a, b);
      const testmaps::ExactReference ref = testmaps::exact_walls(g, a, b);
      ASSERT_TRUE(s.valid);
      ASSERT_EQ(s.line_of_sight, ref.line_of_sight) << "seed " << seed << " pair " << k;
      ASSERT_EQ(s.walls, ref.walls) << "seed " << seed << " pair " << k;
      ASSERT_EQ(grid_segment_crossing(g, b, a).walls, s.walls);
      // Sampling can only miss walls (a chord or a gap shorter than the step), never add one.
      const int sampled = testmaps::sampled_walls(g, a, b, 0.001);
      ASSERT_LE(sampled, s.walls);
      sampled_equal += sampled == s.walls;
      ++total;
    }
  }
  EXPECT_GE(sampled_equal, total * 99 / 100) << sampled_equal << " of " << total;
}

TEST(GridClearance, KnownDistances) {
  const OccupancyGrid g = walled_room();
  EXPECT_NEAR(grid_clearance(g, {4.5, 1.0}, 10.0), 0.5, 1e-12);
  EXPECT_NEAR(grid_clearance(g, {5.05, 2.5}, 10.0), 0.5, 1e-12);   // middle of the door
  EXPECT_NEAR(grid_clearance(g, {5.3, 2.2}, 10.0), std::hypot(0.2, 0.2), 1e-12);  // door jamb corner
  EXPECT_NEAR(grid_clearance(g, {0.3, 4.0}, 10.0), 0.3, 1e-12);    // the map's edge
  EXPECT_EQ(grid_clearance(g, {5.05, 1.0}, 10.0), 0.0);             // inside the wall
  EXPECT_EQ(grid_clearance(g, {4.0, 1.0}, 0.25), 0.25);             // capped
  EXPECT_TRUE(grid_footprint_free(g, {4.8, 1.0}));
  EXPECT_FALSE(grid_footprint_free(g, {4.85, 1.0}));
  EXPECT_TRUE(grid_footprint_free(g, {5.05, 2.5}));  // a 1 m door takes the 0.36 m robot
}

TEST(GridWalls, QueriesDoNotAllocate) {
  const OccupancyGrid g = testmaps::random_map(3);
  int walls = 0;
  double c = 0;
  commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
  for (int k = 0; k < 200; ++k) {
    walls += grid_wall_count(g, {0.05 + 0.03 * k, 0.2}, {7.9 - 0.02 * k, 5.8});
    c += grid_clearance(g, {0.1 + 0.03 * k, 3.0}, 1.0);
  }
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_GT(walls, 0);
  EXPECT_GT(c, 0.0);
}

}  // namespace
}  // namespace commap::planning
