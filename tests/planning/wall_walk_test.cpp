// planning/grid_ray.hpp's walk_wall_runs, the one wall walk under the grid wall count, the wall
// pieces and the realistic signal: runs in the same order both ways, corners, stopping.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "planning/grid_ray.hpp"
#include "planning/wall_count.hpp"
#include "tests/planning/geometry_test_maps.hpp"

namespace commap::planning {
namespace {

using testmaps::fill;

// 10 m x 2 m at 0.1 m: walls one cell thick at x = 2, a thick one at 5-5.5, one at 8.
OccupancyGrid three_walls() {
  OccupancyGrid g(100, 20, 0.1, {0, 0}, Cell::kFree);
  fill(g, 20, 0, 21, 20);
  fill(g, 50, 0, 55, 20);
  fill(g, 80, 0, 81, 20);
  return g;
}

std::vector<int> run_columns(const OccupancyGrid& g, Vec2 a, Vec2 b, int stop_after = 100) {
  std::vector<int> cols;
  walk_wall_runs(
      g.origin(), g.resolution(), a, b, [&](CellIndex c) { return g.at(c) == Cell::kOccupied; },
      [&](CellIndex c) {
        cols.push_back(c.col);
        return static_cast<int>(cols.size()) < stop_after;
      });
  return cols;
}

TEST(WallWalk, RunsComeInTheSameOrderBothWays) {
  const OccupancyGrid g = three_walls();
  const std::vector<int> want = {20, 50, 80};  // the first cell of each run, from the smaller end
  EXPECT_EQ(run_columns(g, {0.55, 1.03}, {9.45, 0.97}), want);
  EXPECT_EQ(run_columns(g, {9.45, 0.97}, {0.55, 1.03}), want);
  EXPECT_EQ(grid_wall_count(g, {0.55, 1.03}, {9.45, 0.97}), 3);
}

TEST(WallWalk, OnRunFalseStopsTheWalkAndSaysSo) {
  const OccupancyGrid g = three_walls();
  EXPECT_EQ(run_columns(g, {0.55, 1.03}, {9.45, 0.97}, 2), (std::vector<int>{20, 50}));
  const WallWalk w = walk_wall_runs(
      g.origin(), g.resolution(), Vec2{0.55, 1.03}, Vec2{9.45, 0.97},
      [&](CellIndex c) { return g.at(c) == Cell::kOccupied; }, [](CellIndex) { return false; });
  EXPECT_FALSE(w.complete);
  EXPECT_TRUE(w.touched);
}

TEST(WallWalk, ACornerTouchBlocksSightButIsNoRun) {
  // The diagonal y = x passes exactly through the corner (0.6, 0.6) that cells (col 6, row 5) and
  // (col 5, row 6) share with the diagonal's cells; (6, 5) is a wall it touches in that point only.
  OccupancyGrid g(20, 20, 0.1, {0, 0}, Cell::kFree);
  fill(g, 6, 5, 7, 6);
  const WallWalk w = walk_wall_runs(
      g.origin(), g.resolution(), Vec2{0.25, 0.25}, Vec2{0.95, 0.95},
      [&](CellIndex c) { return g.at(c) == Cell::kOccupied; }, [](CellIndex) {
        ADD_FAILURE() << "a corner touch started a run";
        return true;
      });
  EXPECT_TRUE(w.complete);
  EXPECT_TRUE(w.touched);
  const SegmentCrossing s = grid_segment_crossing(g, {0.25, 0.25}, {0.95, 0.95});
  EXPECT_FALSE(s.line_of_sight);
  EXPECT_EQ(s.walls, 0);
}

TEST(WallWalk, UnusablePointsAreNotAWalk) {
  const OccupancyGrid g = three_walls();
  const WallWalk w = walk_wall_runs(
      g.origin(), g.resolution(), Vec2{0.5, 1.0}, Vec2{std::nan(""), 1.0}, [](CellIndex) { return true; },
      [](CellIndex) { return true; });
  EXPECT_FALSE(w.complete);
  EXPECT_FALSE(w.touched);
}

}  // namespace
}  // namespace commap::planning
