// Tests of the exact grid traversal (planning/grid_ray.hpp): hand-computed cell lists, and on
// random segments against dense sampling and an exact segment-box test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "planning/grid_ray.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

using Cells = std::vector<std::pair<int, int>>;

Cells walk(Vec2 origin, double res, Vec2 a, Vec2 b) {
  Cells out;
  traverse_segment(origin, res, a, b, [&](CellIndex c) { out.emplace_back(c.col, c.row); });
  return out;
}

// Does the segment a-b meet the closed box [x0,x1]x[y0,y1] grown by eps? (Liang-Barsky clip.)
bool segment_meets_box(Vec2 a, Vec2 b, double x0, double y0, double x1, double y1, double eps) {
  double t0 = 0.0, t1 = 1.0;
  const double d[2] = {b.x - a.x, b.y - a.y};
  const double p0[2] = {a.x, a.y};
  const double lo[2] = {x0 - eps, y0 - eps}, hi[2] = {x1 + eps, y1 + eps};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0) {
      if (p0[k] < lo[k] || p0[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - p0[k]) / d[k], tb = (hi[k] - p0[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

TEST(GridRay, HorizontalSegmentVisitsEachCellInOrder) {
  EXPECT_EQ(walk({0, 0}, 1.0, {0.1, 0.2}, {2.9, 0.8}), (Cells{{0, 0}, {1, 0}, {2, 0}}));
  EXPECT_EQ(walk({0, 0}, 1.0, {2.9, 0.8}, {0.1, 0.2}), (Cells{{2, 0}, {1, 0}, {0, 0}}));
}

TEST(GridRay, SingleCellAndSamePoint) {
  EXPECT_EQ(walk({0, 0}, 1.0, {0.3, 0.3}, {0.7, 0.9}), (Cells{{0, 0}}));
  EXPECT_EQ(walk({0, 0}, 1.0, {5.5, 5.5}, {5.5, 5.5}), (Cells{{5, 5}}));
}

TEST(GridRay, ExactDiagonalVisitsBothSideCellsAtEveryCorner) {
  EXPECT_EQ(walk({0, 0}, 1.0, {0.5, 0.5}, {2.5, 2.5}),
            (Cells{{0, 0}, {1, 0}, {0, 1}, {1, 1}, {2, 1}, {1, 2}, {2, 2}}));
  // Going down-left: the x-side cell first, then the y-side cell, then the diagonal.
  EXPECT_EQ(walk({0, 0}, 1.0, {1.5, 1.5}, {0.5, 0.5}), (Cells{{1, 1}, {0, 1}, {1, 0}, {0, 0}}));
}

TEST(GridRay, CornerSideCellsAreMarked) {
  std::string got;
  traverse_segment(Vec2{0, 0}, 1.0, {0.5, 0.5}, {1.5, 1.5}, [&](CellIndex c, bool side) {
    got += std::to_string(c.col) + "," + std::to_string(c.row) + (side ? "s " : " ");
  });
  EXPECT_EQ(got, "0,0 1,0s 0,1s 1,1 ");
}

TEST(GridRay, ShallowSlopeByHand) {
  // From (0.5, 0.25) to (4.5, 1.25) at 1 m: y crosses 1.0 at x = 3.5, inside column 3.
  EXPECT_EQ(walk({0, 0}, 1.0, {0.5, 0.25}, {4.5, 1.25}),
            (Cells{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}, {4, 1}}));
}

TEST(GridRay, ResolutionOriginAndNegativeCells) {
  // 0.1 m cells, origin (-1, -2): x = -0.95 is column 0, x = -1.05 is column -1 (off the map).
  EXPECT_EQ(walk({-1, -2}, 0.1, {-0.95, -1.95}, {-1.05, -1.95}), (Cells{{0, 0}, {-1, 0}}));
  EXPECT_EQ(walk({-1, -2}, 0.1, {-0.95, -1.95}, {-0.95, -1.65}),
            (Cells{{0, 0}, {0, 1}, {0, 2}, {0, 3}}));
}

TEST(GridRay, PointOnGridLineUsesFloor) {
  // A segment along x = 1.0 runs in column 1; a point exactly on a line belongs to the upper cell.
  EXPECT_EQ(walk({0, 0}, 1.0, {1.0, 0.5}, {1.0, 2.5}), (Cells{{1, 0}, {1, 1}, {1, 2}}));
  EXPECT_EQ(walk({0, 0}, 1.0, {1.0, 0.5}, {0.5, 0.5}), (Cells{{1, 0}, {0, 0}}));
}

TEST(GridRay, VisitorCanStopAndUnusablePointsVisitNothing) {
  int n = 0;
  EXPECT_FALSE(traverse_segment(Vec2{0, 0}, 1.0, {0.5, 0.5}, {9.5, 0.5}, [&](CellIndex c) {
    ++n;
    return c.col < 3;
  }));
  EXPECT_EQ(n, 4);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  n = 0;
  EXPECT_FALSE(traverse_segment(Vec2{0, 0}, 1.0, {nan, 0.5}, {9.5, 0.5}, [&](CellIndex) { ++n; }));
  EXPECT_FALSE(traverse_segment(Vec2{0, 0}, 1.0, {0.5, 0.5}, {9.5, inf}, [&](CellIndex) { ++n; }));
  EXPECT_FALSE(traverse_segment(Vec2{0, 0}, 1.0, {0.5, 0.5}, {1e12, 0.5}, [&](CellIndex) { ++n; }));
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(traverse_segment(Vec2{0, 0}, 1.0, {0.5, 0.5}, {2.5, 0.5}, [&](CellIndex) { ++n; }));
  EXPECT_EQ(n, 3);
}

TEST(GridRay, RandomSegmentsMatchDenseSamplingAndExactGeometry) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-3.0, 12.0);
  const Vec2 origin{-1.3, 0.7};
  const double res = 0.37;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec2 a{u(rng), u(rng)};
    Vec2 b{u(rng), u(rng)};
    if (trial % 10 == 0) b.y = a.y;  // axis-parallel cases too
    if (trial % 10 == 1) b.x = a.x;
    const Cells cells = walk(origin, res, a, b);
    const std::set<std::pair<int, int>> visited(cells.begin(), cells.end());
    ASSERT_EQ(visited.size(), cells.size()) << "a cell visited twice";

    const auto ca = std::pair{static_cast<int>(std::floor((a.x - origin.x) / res)),
                              static_cast<int>(std::floor((a.y - origin.y) / res))};
    const auto cb = std::pair{static_cast<int>(std::floor((b.x - origin.x) / res)),
                              static_cast<int>(std::floor((b.y - origin.y) / res))};
    ASSERT_EQ(cells.front(), ca);
    ASSERT_EQ(cells.back(), cb);
    // Random points never hit a corner exactly: one cell per axis step.
    ASSERT_EQ(cells.size(), 1u + std::abs(cb.first - ca.first) + std::abs(cb.second - ca.second));
    for (std::size_t i = 1; i < cells.size(); ++i) {
      ASSERT_EQ(std::abs(cells[i].first - cells[i - 1].first) +
                    std::abs(cells[i].second - cells[i - 1].second),
                1)
          << "steps must be to 4-neighbours";
    }
    // Every visited cell really meets the segment...
    for (auto [col, row] : cells) {
      const double x0 = origin.x + col * res, y0 = origin.y + row * res;
      ASSERT_TRUE(segment_meets_box(a, b, x0, y0, x0 + res, y0 + res, 1e-9))
          << "cell " << col << "," << row << " is not on the segment";
    }
    // ...and every cell a dense sampling of the segment lands in is visited.
    const int samples = 4000;
    for (int s = 0; s <= samples; ++s) {
      const double t = static_cast<double>(s) / samples;
      const Vec2 p = a + t * (b - a);
      const auto c = std::pair{static_cast<int>(std::floor((p.x - origin.x) / res)),
                               static_cast<int>(std::floor((p.y - origin.y) / res))};
      ASSERT_TRUE(visited.count(c)) << "sampled cell " << c.first << "," << c.second << " missed";
    }
    // The reverse segment covers the same cells.
    const Cells back = walk(origin, res, b, a);
    const std::set<std::pair<int, int>> back_set(back.begin(), back.end());
    ASSERT_EQ(back_set, visited);
  }
}

TEST(GridRay, DoesNotAllocate) {
  long sum = 0;
  commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
  for (int i = 0; i < 100; ++i) {
    traverse_segment(Vec2{0, 0}, 0.1, {0.05, 0.05 * i}, {79.9, 29.9 - 0.1 * i},
                     [&](CellIndex c) { sum += c.col + c.row; });
  }
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_GT(sum, 0);
}

}  // namespace
}  // namespace commap::planning
