// Tests of the free space: clearance against a brute-force distance, inflation on layouts with
// known answers, components (no corner cutting), uniform allocation-free sampling, real maps.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include "common/rng.hpp"
#include "planning/free_space.hpp"
#include "planning/map_loader.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

OccupancyGrid room(int w, int h, double res = 0.1) { return OccupancyGrid(w, h, res, {0.0, 0.0}, Cell::kFree); }

TEST(FreeSpace, ClearanceMatchesBruteForceOnRandomGrids) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 5 + static_cast<int>(rng() % 40), h = 5 + static_cast<int>(rng() % 30);
    OccupancyGrid g = room(w, h, 0.05);
    const unsigned density = 2 + rng() % 30;  // percent of blocked cells
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c)
        if (rng() % 100 < density) g.set({c, r}, rng() % 2 ? Cell::kOccupied : Cell::kUnknown);
    FreeSpace fs(g, 0.12);
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        double best = 1e300;  // squared centre distance to the nearest blocked cell or off-map cell
        for (int rr = -1; rr <= h; ++rr)
          for (int cc = -1; cc <= w; ++cc)
            if (!g.is_free({cc, rr})) best = std::min(best, double((cc - c) * (cc - c) + (rr - r) * (rr - r)));
        const double want = best == 0.0 ? 0.0 : std::max(0.0, std::sqrt(best) - std::sqrt(0.5)) * 0.05;
        ASSERT_NEAR(fs.clearance({c, r}), want, 1e-12) << "cell " << c << "," << r << " trial " << trial;
        ASSERT_EQ(fs.is_free(CellIndex{c, r}), g.is_free({c, r}) && want >= 0.12) << c << "," << r;
      }
    }
  }
}

TEST(FreeSpace, InflatesByTheFootprintRadius) {
  // A 2 m x 2 m free room: the map's edge is the wall. A cell is free space when
  // (distance to the edge cell's centre - 0.707 cells) * 0.1 >= 0.18, i.e. columns 2..17.
  FreeSpace fs(room(20, 20));
  EXPECT_EQ(fs.free_cells(), 16u * 16u);
  EXPECT_NEAR(fs.free_area_m2(), 2.56, 1e-9);
  EXPECT_FALSE(fs.is_free(CellIndex{1, 10}));
  EXPECT_TRUE(fs.is_free(CellIndex{2, 10}));
  EXPECT_TRUE(fs.is_free(CellIndex{17, 10}));
  EXPECT_FALSE(fs.is_free(CellIndex{18, 10}));
  EXPECT_NEAR(fs.clearance({2, 10}), (3 - std::sqrt(0.5)) * 0.1, 1e-12);
  EXPECT_EQ(fs.clearance({-1, 0}), 0.0);
  EXPECT_FALSE(fs.is_free(Vec2{-5.0, 1.0}));
  EXPECT_FALSE(fs.is_free(Vec2{std::nan(""), 1.0}));
  EXPECT_EQ(fs.component_count(), 1);

  // One unknown cell in the middle is inflated exactly like an occupied one.
  OccupancyGrid g = room(20, 20);
  g.set({10, 10}, Cell::kUnknown);
  FreeSpace with_unknown(g);
  EXPECT_FALSE(with_unknown.is_free(CellIndex{10, 10}));
  EXPECT_FALSE(with_unknown.is_free(CellIndex{12, 10}));  // 2 cells: 0.129 m < 0.18
  EXPECT_FALSE(with_unknown.is_free(CellIndex{12, 11}));  // sqrt(5) cells: 0.153 m
  EXPECT_TRUE(with_unknown.is_free(CellIndex{12, 12}));   // sqrt(8) cells: 0.212 m
  EXPECT_TRUE(with_unknown.is_free(CellIndex{13, 10}));   // 3 cells: 0.229 m
}

OccupancyGrid two_rooms(int door_cells) {
  // 60 x 30 cells; a wall at column 30 with a centred doorway of door_cells free cells.
  OccupancyGrid g = room(60, 30);
  for (int r = 0; r < 30; ++r)
    if (std::abs(2 * r + 1 - 30) > door_cells) g.set({30, r}, Cell::kOccupied);
  return g;
}

TEST(FreeSpace, FarAndNanPointsAreOutsideTheMap) {
  const OccupancyGrid g = room(10, 10);
  const FreeSpace fs(g);
  for (const Vec2 p : {Vec2{1e300, 0.5}, Vec2{-1e300, 0.5}, Vec2{0.5, std::nan("")}, Vec2{0.5, 1e12}}) {
    EXPECT_FALSE(g.in_bounds(g.cell_of(p)));
    EXPECT_EQ(g.at(g.cell_of(p)), Cell::kOccupied);
    EXPECT_FALSE(fs.is_free(p));
    EXPECT_EQ(fs.component(p), -1);
  }
  EXPECT_EQ(g.cell_of({1e300, 0.0}).col, 1 << 30);
  EXPECT_EQ(g.cell_of({std::nan(""), 0.0}).col, -(1 << 30));
  EXPECT_EQ(g.cell_of({0.95, 0.05}), (CellIndex{9, 0}));
}

TEST(FreeSpace, ComponentsSplitAtDoorsTooNarrowForTheRobot) {
  // The robot (0.36 m wide) needs the door cell 3 cells from each jamb: 5 free cells suffice.
  FreeSpace narrow(two_rooms(4));
  EXPECT_EQ(narrow.component_count(), 2);
  EXPECT_NE(narrow.component(CellIndex{10, 15}), narrow.component(CellIndex{50, 15}));
  EXPECT_GE(narrow.component(CellIndex{10, 15}), 0);
  FreeSpace wide(two_rooms(6));
  EXPECT_EQ(wide.component_count(), 1);
  EXPECT_EQ(wide.component(CellIndex{10, 15}), wide.component(CellIndex{50, 15}));
  EXPECT_EQ(wide.component_cells(0), wide.free_cells());
  EXPECT_EQ(wide.component(CellIndex{30, 0}), -1);
}

TEST(FreeSpace, ComponentsNeverCutCorners) {
  // Radius 0: the free space is the map's free cells. Two cells touching only at a corner are not
  // connected; sizes order the components (0 is the largest).
  OccupancyGrid g(5, 5, 0.1, {0, 0}, Cell::kOccupied);
  g.set({1, 1}, Cell::kFree);
  g.set({2, 2}, Cell::kFree);
  g.set({3, 2}, Cell::kFree);
  FreeSpace fs(g, 0.0);
  EXPECT_EQ(fs.component_count(), 2);
  EXPECT_EQ(fs.component(CellIndex{2, 2}), 0);
  EXPECT_EQ(fs.component(CellIndex{3, 2}), 0);
  EXPECT_EQ(fs.component(CellIndex{1, 1}), 1);
  EXPECT_EQ(fs.component_cells(0), 2u);
  EXPECT_EQ(fs.component_cells(1), 1u);
  EXPECT_EQ(fs.component_cells(2), 0u);
  g.set({2, 1}, Cell::kFree);  // now the diagonal has a free cell beside it
  EXPECT_EQ(FreeSpace(g, 0.0).component_count(), 1);
}

TEST(FreeSpace, SamplesUniformlyOverTheFreeAreaWithoutAllocating) {
  FreeSpace fs(two_rooms(4));
  const int left = fs.component(CellIndex{10, 15});
  const std::size_t n_left = fs.component_cells(left);
  const std::size_t n_all = fs.free_cells();
  std::vector<int> hits(60 * 30, 0);
  std::mt19937_64 rng(5);
  constexpr int kDraws = 200000;
  int in_left = 0;
  {
    commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
    for (int i = 0; i < kDraws; ++i) {
      const auto p = fs.sample(rng);
      ASSERT_TRUE(p.has_value());
      ASSERT_TRUE(fs.is_free(*p));
      const CellIndex c = fs.cell_of(*p);
      ++hits[fs.index(c)];
      if (fs.component(c) == left) ++in_left;
    }
    for (int i = 0; i < 1000; ++i) {
      const auto p = fs.sample(rng, left);
      ASSERT_TRUE(p.has_value());
      ASSERT_EQ(fs.component(*p), left);
    }
    EXPECT_EQ(wire.violations(), 0u);
  }
  // Each component gets draws in proportion to its area (binomial, 5 standard deviations).
  const double p_left = double(n_left) / double(n_all);
  EXPECT_NEAR(in_left, kDraws * p_left, 5 * std::sqrt(kDraws * p_left * (1 - p_left)));
  // Every free cell is drawn about equally often, and no other cell ever.
  const double expect = double(kDraws) / double(n_all);
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 60; ++c) {
      const int h = hits[fs.index({c, r})];
      if (!fs.is_free(CellIndex{c, r})) {
        ASSERT_EQ(h, 0);
      } else {
        ASSERT_NEAR(h, expect, 6 * std::sqrt(expect)) << c << "," << r;
      }
    }
  }
  // Inside a cell the point is uniform too: the fractional parts fill both halves equally.
  int low_x = 0;
  for (int i = 0; i < 10000; ++i) {
    const Vec2 p = *fs.sample(rng);
    if (std::fmod(p.x / 0.1, 1.0) < 0.5) ++low_x;
  }
  EXPECT_NEAR(low_x, 5000, 5 * 50);
  // The same seed gives the same locations.
  std::mt19937_64 a(9), b(9);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(*fs.sample(a), *fs.sample(b));
  EXPECT_FALSE(fs.sample(rng, fs.component_count()).has_value());
  OccupancyGrid walls(10, 10, 0.1, {0, 0}, Cell::kOccupied);
  EXPECT_FALSE(FreeSpace(walls).sample(rng).has_value());
}

// The SplitMix64 overload: uniform over cells and components as the template, allocation-free,
// and pinned: these numbers are the same on every platform (the simulator replays byte for byte).
TEST(FreeSpace, SplitMix64SampleIsUniformAndPinned) {
  FreeSpace fs(two_rooms(4));
  const int left = fs.component(CellIndex{10, 15});
  const double p_left = double(fs.component_cells(left)) / double(fs.free_cells());
  SplitMix64 rng(5);
  constexpr int kDraws = 100000;
  int in_left = 0;
  std::vector<int> hits(60 * 30, 0);
  {
    commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
    for (int i = 0; i < kDraws; ++i) {
      const auto p = fs.sample(rng);
      ASSERT_TRUE(p.has_value());
      ASSERT_TRUE(fs.is_free(*p));
      ++hits[fs.index(fs.cell_of(*p))];
      if (fs.component(*p) == left) ++in_left;
      const auto q = fs.sample(rng, left);
      ASSERT_TRUE(q.has_value());
      ASSERT_EQ(fs.component(*q), left);
    }
    EXPECT_EQ(wire.violations(), 0u);
  }
  EXPECT_NEAR(in_left, kDraws * p_left, 5 * std::sqrt(kDraws * p_left * (1 - p_left)));
  const double expect = double(kDraws) / double(fs.free_cells());
  for (int r = 0; r < 30; ++r)
    for (int c = 0; c < 60; ++c)
      if (fs.is_free(CellIndex{c, r})) {
        ASSERT_NEAR(hits[fs.index({c, r})], expect, 6 * std::sqrt(expect)) << c << "," << r;
      }
  EXPECT_FALSE(fs.sample(rng, fs.component_count()).has_value());
  OccupancyGrid walls(10, 10, 0.1, {0, 0}, Cell::kOccupied);
  EXPECT_FALSE(FreeSpace(walls).sample(rng).has_value());
  SplitMix64 pinned(9);
  const Vec2 first = *fs.sample(pinned), second = *fs.sample(pinned, left);
  EXPECT_EQ(first.x, 3.7750694892958281);
  EXPECT_EQ(first.y, 1.1265322440599184);
  EXPECT_EQ(second.x, 1.2262553421823528);
  EXPECT_EQ(second.y, 2.2114608087926677);
}

TEST(FreeSpace, LineOfSightStaysInTheFreeSpace) {
  FreeSpace fs(two_rooms(4));
  EXPECT_TRUE(fs.line_of_sight({0.5, 0.5}, {2.5, 2.5}));
  EXPECT_FALSE(fs.line_of_sight({0.5, 1.5}, {5.5, 1.5}));  // through the wall
  EXPECT_FALSE(fs.line_of_sight({0.5, 1.5}, {0.5, 2.95}));  // into the inflated edge
  EXPECT_FALSE(fs.line_of_sight({0.5, 1.5}, {-3.0, 1.5}));  // off the map
}

TEST(FreeSpace, RealMapsHaveALargeConnectedFreeSpace) {
  if (!std::filesystem::exists("../shared/maps/willow-full.yaml")) GTEST_SKIP() << "../shared/maps is absent: real-map test skipped";
  for (const char* yaml : {"../shared/maps/willow-full.yaml", "../shared/maps/grass.yaml"}) {
    auto m = load_map(yaml);
    ASSERT_TRUE(m.ok()) << m.error().message;
    FreeSpace fs(m.value().grid);
    // The largest component holds most of the free space (the rest are specks and closed rooms).
    EXPECT_GT(fs.component_cells(0), fs.free_cells() / 2) << yaml;
    EXPECT_GT(fs.free_area_m2(), 500.0) << yaml;
    std::mt19937_64 rng(1);
    for (int i = 0; i < 100; ++i) EXPECT_GE(fs.clearance(fs.cell_of(*fs.sample(rng, 0))), 0.18);
  }
}

}  // namespace
}  // namespace commap::planning
