// Tests of the travel table: bad arguments, layouts with known answers (an open room, a wall
// through a coarse square, separate rooms), symmetry, no allocation when read, and the accuracy
// against the fine distance field on the shipped office and cluttered maps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "common/rng.hpp"
#include "planning/distance_field.hpp"
#include "planning/environments.hpp"
#include "planning/travel_table.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

OccupancyGrid walled_room(int w, int h) {
  OccupancyGrid g(w, h, 0.1, {0.0, 0.0}, Cell::kFree);
  for (int c = 0; c < w; ++c) {
    g.set({c, 0}, Cell::kOccupied);
    g.set({c, h - 1}, Cell::kOccupied);
  }
  for (int r = 0; r < h; ++r) {
    g.set({0, r}, Cell::kOccupied);
    g.set({w - 1, r}, Cell::kOccupied);
  }
  return g;
}

TEST(TravelTable, RefusesBadCellSizesAndTooManyCells) {
  const OccupancyGrid g = walled_room(60, 40);
  const FreeSpace fs(g);
  for (const double bad : {0.1, 5.5, -1.0, std::nan("")}) {
    auto t = TravelTable::build(fs, bad);
    ASSERT_FALSE(t.ok()) << bad;
    EXPECT_NE(t.error().message.find("cell size"), std::string::npos) << t.error().message;
  }
  auto small = TravelTable::build(fs, 1.0, 10);  // 6 x 4 m of free space needs 24 cells
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.error().message.find("max_cells"), std::string::npos) << small.error().message;
  auto fits = TravelTable::build(fs, 1.0, 24);
  ASSERT_TRUE(fits.ok()) << fits.error().message;
  EXPECT_EQ(fits.value()->cells(), 24u);
  EXPECT_EQ(fits.value()->bytes(), 24u * 25u / 2u * 2u);
  EXPECT_DOUBLE_EQ(fits.value()->cell_m(), 1.0);
  auto rounded = TravelTable::build(fs, 0.46);  // 4.6 fine cells: squares of 5, 0.5 m
  ASSERT_TRUE(rounded.ok());
  EXPECT_NEAR(rounded.value()->cell_m(), 0.5, 1e-12);
}

TEST(TravelTable, OpenRoomIsNearEuclidean) {
  const OccupancyGrid g = walled_room(200, 150);
  const FreeSpace fs(g);
  auto built = TravelTable::build(fs);
  ASSERT_TRUE(built.ok()) << built.error().message;
  const TravelTable& t = *built.value();
  SplitMix64 rng(3);
  for (int i = 0; i < 2000; ++i) {
    const Vec2 a = *fs.sample(rng), b = *fs.sample(rng);
    const double d = t.distance(a, b), e = TravelTable::straight(a, b);
    // Never below the straight line (up to the decimetre rounding); above it by at most the two
    // legs (each within a square's diagonal of its representative) and the lattice's zig-zag.
    ASSERT_GE(d, e - 0.05 - 1e-9) << i;
    ASSERT_LE(d, e * 1.03 + 1.6) << i;
  }
}

TEST(TravelTable, WallThroughASquareSplitsIt) {
  // A wall along x = 2.45 m from the bottom up to y = 3 m, in a 5 m x 4 m room: points 0.8 m
  // apart on either side (in the same 1 m square column) must go round its end.
  OccupancyGrid g = walled_room(50, 40);
  for (int r = 0; r < 30; ++r) g.set({24, r}, Cell::kOccupied);
  const FreeSpace fs(g);
  auto built = TravelTable::build(fs);
  ASSERT_TRUE(built.ok());
  const TravelTable& t = *built.value();
  const Vec2 a{2.05, 0.55}, b{2.85, 0.55};
  ASSERT_TRUE(fs.is_free(a) && fs.is_free(b));
  DistanceField field(fs);
  ASSERT_TRUE(field.compute(a));
  const double fine = field.distance(b);
  EXPECT_GT(fine, 5.0);
  EXPECT_NEAR(t.distance(a, b), fine, 1.5);
  EXPECT_GT(t.cells(), 20u);  // more nodes than the 20 squares: the wall splits some
}

TEST(TravelTable, NotFreeOrNotConnectedIsInfinite) {
  OccupancyGrid g = walled_room(80, 30);
  for (int r = 0; r < 30; ++r) g.set({40, r}, Cell::kOccupied);  // two rooms, no door
  const FreeSpace fs(g);
  ASSERT_EQ(fs.component_count(), 2);
  auto built = TravelTable::build(fs);
  ASSERT_TRUE(built.ok());
  const TravelTable& t = *built.value();
  const Vec2 left{1.5, 1.5}, left2{3.0, 1.2}, right{6.0, 1.5};
  EXPECT_TRUE(std::isfinite(t.distance(left, left2)));
  EXPECT_EQ(t.distance(left, right), kInf);
  EXPECT_EQ(t.distance(left, Vec2{4.05, 1.5}), kInf);  // the wall
  EXPECT_EQ(t.distance(Vec2{-3.0, 1.0}, left), kInf);  // off the map
  EXPECT_EQ(t.distance(Vec2{std::nan(""), 1.0}, left), kInf);
  EXPECT_EQ(t.distance(left, left), 0.0);
}

TEST(TravelTable, SymmetricAndAllocationFree) {
  auto env = load_environment("office");
  ASSERT_TRUE(env.ok()) << env.error().message;
  const FreeSpace fs(env.value().grid);
  auto built = TravelTable::build(fs);
  ASSERT_TRUE(built.ok());
  const TravelTable& t = *built.value();
  SplitMix64 rng(8);
  std::vector<Vec2> pts;
  for (int i = 0; i < 400; ++i) pts.push_back(*fs.sample(rng));
  double sum = 0.0;
  commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double d = t.distance(pts[i], pts[i + 1]);
    ASSERT_EQ(d, t.distance(pts[i + 1], pts[i]));
    ASSERT_EQ(d, t.distance(t.locate(pts[i]), t.locate(pts[i + 1])));
    sum += d;
  }
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_TRUE(std::isfinite(sum));  // office's free space is one component
}

// The table against the fine 16-connected distance field, on random pairs of the robots'
// component. The field measures between cell centres, so its own answer for exact points is
// within a cell's diagonal either way; the bound below is what the table promises the planner:
// within 1.5 m + 5 % for 95 % of pairs, within 2.5 m + 5 % for all of them (the README lists the
// measured quantiles).
void check_against_field(const char* env_name, std::uint64_t seed) {
  auto env = load_environment(env_name);
  ASSERT_TRUE(env.ok()) << env.error().message;
  const FreeSpace fs(env.value().grid);
  auto built = TravelTable::build(fs);
  ASSERT_TRUE(built.ok()) << built.error().message;
  const TravelTable& t = *built.value();
  DistanceField field(fs);
  SplitMix64 rng(seed);
  std::vector<double> err, rel;
  int within_95 = 0, total = 0;
  double worst = 0.0;
  for (int s = 0; s < 40; ++s) {
    const Vec2 a = *fs.sample(rng, 0);
    ASSERT_TRUE(field.compute(a));
    for (int k = 0; k < 60; ++k) {
      const Vec2 b = *fs.sample(rng, 0);
      const double fine = field.distance(b), coarse = t.distance(a, b);
      ASSERT_TRUE(std::isfinite(fine) && std::isfinite(coarse));
      const double e = coarse - fine;
      err.push_back(e);
      ++total;
      if (std::abs(e) <= 1.5 + 0.05 * fine) ++within_95;
      worst = std::max(worst, std::abs(e) - 0.05 * fine);
      ASSERT_LE(std::abs(e), 2.5 + 0.05 * fine) << env_name << ": " << a.x << "," << a.y << " -> " << b.x << "," << b.y
                                               << " table " << coarse << " field " << fine;
    }
  }
  std::vector<double> abs_err(err.size());
  for (std::size_t i = 0; i < err.size(); ++i) abs_err[i] = std::abs(err[i]);
  std::sort(abs_err.begin(), abs_err.end());
  double mean = 0.0;
  for (const double e : err) mean += e;
  mean /= static_cast<double>(err.size());
  std::printf("%s: %zu nodes, %zu table bytes; table - field over %d pairs: mean %+.3f m, |err| median %.3f, "
              "95%% %.3f, max %.3f m; max(|err| - 5%% of field) %.3f m; within 1.5 m + 5%%: %.1f%%\n",
              env_name, t.cells(), t.bytes(), total, mean, abs_err[abs_err.size() / 2],
              abs_err[abs_err.size() * 95 / 100], abs_err.back(), worst, 100.0 * within_95 / total);
  EXPECT_GE(within_95, total * 95 / 100) << env_name;
}

TEST(TravelTable, OfficeIsCloseToTheDistanceField) { check_against_field("office", 21); }
TEST(TravelTable, ClutteredIsCloseToTheDistanceField) { check_against_field("cluttered", 22); }

}  // namespace
}  // namespace commap::planning
