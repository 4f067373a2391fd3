// Tests of the wall pieces (planning/wall_pieces.hpp): 8-connected labels, the pieces a segment
// crosses (agreeing with grid_wall_count on random maps, symmetric in its ends, capped), and no
// allocation in crossed().
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "planning/wall_count.hpp"
#include "planning/wall_pieces.hpp"
#include "tests/planning/geometry_test_maps.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

using testmaps::fill;

TEST(WallPieces, EightConnectedLabelsInScanOrder) {
  OccupancyGrid g(20, 10, 0.1, {0, 0}, Cell::kFree);
  fill(g, 2, 0, 3, 10);                  // piece 0: a full-height wall at column 2
  for (int i = 0; i < 4; ++i) g.set({10 + i, 2 + i}, Cell::kOccupied);  // a diagonal: one piece
  g.set({16, 1}, Cell::kOccupied);       // a lone cell, lower than the diagonal's start
  g.set({18, 8}, Cell::kUnknown);        // unknown is no wall
  const WallPieces p(g);
  EXPECT_EQ(p.piece_count(), 3);
  EXPECT_EQ(p.piece_of({2, 0}), 0);
  EXPECT_EQ(p.piece_of({2, 9}), 0);
  // Scan order: row 1 holds the lone cell before row 2 reaches the diagonal.
  EXPECT_EQ(p.piece_of({16, 1}), 1);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.piece_of({10 + i, 2 + i}), 2) << i;
  EXPECT_EQ(p.piece_of({0, 0}), -1);
  EXPECT_EQ(p.piece_of({18, 8}), -1);
  EXPECT_EQ(p.piece_of({-1, 0}), -1);
  EXPECT_EQ(p.piece_of({20, 0}), -1);
}

TEST(WallPieces, CrossingsNameThePiecesInOrderAndRepeats) {
  // Two walls joined at the top (a U upside down: one piece crossed twice) and a separate one.
  OccupancyGrid g(100, 60, 0.1, {0, 0}, Cell::kFree);
  fill(g, 20, 10, 21, 60);
  fill(g, 40, 10, 41, 60);
  fill(g, 20, 55, 41, 60);
  fill(g, 70, 0, 71, 50);
  const WallPieces p(g);
  ASSERT_EQ(p.piece_count(), 2);
  const int u = p.piece_of({20, 30}), lone = p.piece_of({70, 20});
  ASSERT_NE(u, lone);
  std::uint16_t out[WallPieces::kMaxCrossed];
  const Vec2 a{0.55, 3.03}, b{9.55, 2.91};
  ASSERT_EQ(p.crossed(a, b, out), 3);
  EXPECT_EQ(out[0], u);
  EXPECT_EQ(out[1], u);
  EXPECT_EQ(out[2], lone);
  EXPECT_EQ(grid_wall_count(g, a, b), 3);
  // Below the U's legs: only the lone wall.
  ASSERT_EQ(p.crossed({0.55, 0.5}, {9.55, 0.52}, out), 1);
  EXPECT_EQ(out[0], lone);
  // No wall, and unusable points.
  EXPECT_EQ(p.crossed({0.55, 0.5}, {1.55, 0.52}, out), 0);
  EXPECT_EQ(p.crossed({std::nan(""), 0.5}, {1.55, 0.52}, out), 0);
}

TEST(WallPieces, OffTheGridIsItsOwnCrossing) {
  OccupancyGrid g(50, 50, 0.1, {0, 0}, Cell::kFree);
  const WallPieces p(g);
  std::uint16_t out[WallPieces::kMaxCrossed];
  ASSERT_EQ(p.crossed({2.0, 2.0}, {7.0, 2.0}, out), 1);
  EXPECT_EQ(out[0], WallPieces::kOffMap);
}

TEST(WallPieces, AgreesWithWallCountAndIsSymmetricOnRandomMaps) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(0.0, 8.0), uy(0.0, 6.0);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const OccupancyGrid g = testmaps::random_map(seed);
    const WallPieces p(g);
    for (int k = 0; k < 400; ++k) {
      const Vec2 a{ux(rng), uy(rng)}, b{ux(rng), uy(rng)};
      std::uint16_t ab[WallPieces::kMaxCrossed], ba[WallPieces::kMaxCrossed];
      const int n = p.crossed(a, b, ab);
      ASSERT_EQ(p.crossed(b, a, ba), n);
      for (int i = 0; i < n; ++i) EXPECT_EQ(ab[i], ba[i]);
      EXPECT_EQ(n, std::min(grid_wall_count(g, a, b), WallPieces::kMaxCrossed)) << seed << " " << k;
      // Every crossing names a piece of an occupied cell (the map has no off-grid segment).
      for (int i = 0; i < n; ++i) EXPECT_LT(ab[i], p.piece_count());
    }
  }
}

TEST(WallPieces, CapsAtTheSpanAndAtKMaxCrossed) {
  OccupancyGrid g(200, 10, 0.1, {0, 0}, Cell::kFree);
  for (int c = 5; c < 200; c += 10) fill(g, c, 0, c + 1, 10);  // 20 separate walls
  const WallPieces p(g);
  ASSERT_EQ(p.piece_count(), 20);
  std::uint16_t out[16];
  EXPECT_EQ(p.crossed({0.1, 0.5}, {19.9, 0.5}, std::span<std::uint16_t>(out, 16)), WallPieces::kMaxCrossed);
  for (int i = 0; i < WallPieces::kMaxCrossed; ++i) EXPECT_EQ(out[i], i);
  EXPECT_EQ(p.crossed({0.1, 0.5}, {19.9, 0.5}, std::span<std::uint16_t>(out, 3)), 3);
  // From the other end: the same first pieces (walked from the smaller end).
  EXPECT_EQ(p.crossed({19.9, 0.5}, {0.1, 0.5}, std::span<std::uint16_t>(out, 3)), 3);
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(out[2], 2);
}

TEST(WallPieces, CrossedDoesNotAllocate) {
  const OccupancyGrid g = testmaps::random_map(3);
  const WallPieces p(g);
  std::uint16_t out[WallPieces::kMaxCrossed];
  int total = 0;
  test::HeapTripwire trip(test::HeapTripwire::Mode::kFail);
  for (int k = 0; k < 100; ++k) total += p.crossed({0.05 + 0.07 * k, 0.3}, {7.9, 5.7 - 0.05 * k}, out);
  EXPECT_EQ(trip.violations(), 0u);
  EXPECT_GT(total, 0);
}

}  // namespace
}  // namespace commap::planning
