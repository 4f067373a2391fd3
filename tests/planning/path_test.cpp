// Tests of path extraction and smoothing: straight lines in the open, detours around walls and
// corners, every leg in line of sight on the inflated grid, no longer than the field's distance.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "planning/distance_field.hpp"
#include "planning/map_loader.hpp"

namespace commap::planning {
namespace {

// Checks what every path must satisfy, returns its length.
double check_path(const FreeSpace& fs, const Path& p, Vec2 from, Vec2 to) {
  EXPECT_GE(p.waypoints.size(), 2u);
  if (p.waypoints.size() < 2) return 0.0;
  EXPECT_EQ(p.waypoints[0], from);
  EXPECT_EQ(p.waypoints.back(), to);
  for (std::size_t i = 1; i < p.waypoints.size(); ++i) {
    EXPECT_TRUE(fs.line_of_sight(p.waypoints[i - 1], p.waypoints[i])) << "leg " << i;
  }
  EXPECT_GE(p.length_m(), distance(from, to) - 1e-12);
  return p.length_m();
}

TEST(Path, OpenRoomIsOneStraightLeg) {
  FreeSpace fs(OccupancyGrid(60, 40, 0.1, {0, 0}, Cell::kFree));
  DistanceField field(fs);
  const Vec2 src{0.83, 0.61}, from{5.12, 3.37};
  ASSERT_TRUE(field.compute(src));
  Path p;
  ASSERT_EQ(field.path_to_source(from, p), PathStatus::kOk);
  EXPECT_EQ(p.waypoints.size(), 2u);
  EXPECT_NEAR(check_path(fs, p, from, src), distance(from, src), 1e-12);
  // From inside the source's own cell too.
  ASSERT_EQ(field.path_to_source({0.86, 0.64}, p), PathStatus::kOk);
  EXPECT_EQ(p.waypoints.size(), 2u);
}

TEST(Path, GoesAroundAWallThroughTheGap) {
  // 8 m x 6 m room; a wall at x = 4 m from the floor up to y = 4.5 m: the way round is the gap.
  OccupancyGrid g(80, 60, 0.1, {0, 0}, Cell::kFree);
  for (int r = 0; r < 45; ++r) g.set({40, r}, Cell::kOccupied);
  FreeSpace fs(g);
  DistanceField field(fs);
  const Vec2 src{2.0, 1.0}, from{6.0, 1.0};
  ASSERT_TRUE(field.compute(src));
  Path p;
  ASSERT_EQ(field.path_to_source(from, p), PathStatus::kOk);
  const double len = check_path(fs, p, from, src);
  // A few waypoints round the wall's end, above it and in the free space (its clearance).
  EXPECT_GE(p.waypoints.size(), 4u);
  EXPECT_LE(p.waypoints.size(), 5u);
  for (std::size_t i = 1; i + 1 < p.waypoints.size(); ++i) {
    EXPECT_GT(p.waypoints[i].y, 4.5);
    EXPECT_TRUE(fs.is_free(p.waypoints[i]));
    EXPECT_GE(fs.clearance(fs.cell_of(p.waypoints[i])), 0.18);
  }
  // Not longer than the grid path (up to the exact end points within their cells).
  EXPECT_LE(len, field.distance(from) + 0.1 * std::sqrt(2.0));
  // Close to the true shortest way round the inflated wall end (two legs via (4, 4.5 + ~0.25)).
  const Vec2 corner{4.0, 4.5 + 0.25};
  EXPECT_LT(len, distance(from, corner) + distance(corner, src) + 0.3);

  Path back;
  ASSERT_EQ(field.path_from_source(from, back), PathStatus::kOk);
  ASSERT_EQ(back.waypoints.size(), p.waypoints.size());
  for (std::size_t i = 0; i < p.waypoints.size(); ++i) EXPECT_EQ(back.waypoints[i], p.waypoints[p.waypoints.size() - 1 - i]);
}

TEST(Path, LShapedCorridorHasOneTurn) {
  // A 1 m wide corridor along the bottom then up the right side of a 10 m x 10 m block.
  OccupancyGrid g(100, 100, 0.1, {0, 0}, Cell::kOccupied);
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 100; ++c) g.set({c, r}, Cell::kFree);
  for (int r = 0; r < 100; ++r)
    for (int c = 90; c < 100; ++c) g.set({c, r}, Cell::kFree);
  FreeSpace fs(g);
  DistanceField field(fs);
  const Vec2 src{0.5, 0.5}, from{9.5, 9.5};
  ASSERT_TRUE(field.compute(src));
  Path p;
  ASSERT_EQ(field.path_to_source(from, p), PathStatus::kOk);
  check_path(fs, p, from, src);
  EXPECT_LE(p.waypoints.size(), 4u);
  EXPECT_GE(p.waypoints.size(), 3u);
  EXPECT_LT(p.length_m(), 19.0);
}

TEST(Path, SmoothingKeepsEndsAndDropsCollinearPoints) {
  FreeSpace fs(OccupancyGrid(30, 30, 0.1, {0, 0}, Cell::kFree), 0.0);
  Path p;
  std::vector<Vec2> line;
  for (int i = 0; i < 20; ++i) line.push_back({0.55 + 0.1 * i, 0.55 + 0.1 * i});
  ASSERT_TRUE(smooth_path(fs, line, p));
  ASSERT_EQ(p.waypoints.size(), 2u);
  EXPECT_EQ(p.waypoints[0], line.front());
  EXPECT_EQ(p.waypoints[1], line.back());
  ASSERT_TRUE(smooth_path(fs, std::span<const Vec2>(line.data(), 1), p));
  EXPECT_EQ(p.waypoints.size(), 1u);
  ASSERT_TRUE(smooth_path(fs, std::span<const Vec2>(), p));
  EXPECT_TRUE(p.waypoints.empty());
}

TEST(Path, TooManyTurnsIsReportedNotTruncatedSilently) {
  // A serpentine of 1-cell corridors (radius 0): 200 switchbacks need about 400 waypoints.
  const int lanes = 201;
  OccupancyGrid g(12, 2 * lanes + 1, 0.1, {0, 0}, Cell::kOccupied);
  for (int k = 0; k < lanes; ++k) {
    const int r = 2 * k + 1;
    for (int c = 1; c < 11; ++c) g.set({c, r}, Cell::kFree);
    if (k + 1 < lanes) g.set({k % 2 == 0 ? 10 : 1, r + 1}, Cell::kFree);
  }
  FreeSpace fs(g, 0.0);
  ASSERT_EQ(fs.component_count(), 1);
  DistanceField field(fs);
  ASSERT_TRUE(field.compute(CellIndex{1, 1}));
  Path p;
  EXPECT_EQ(field.path_to_source(fs.centre_of({1, 2 * lanes - 1}), p), PathStatus::kTooManyWaypoints);
  EXPECT_EQ(p.waypoints.size(), kMaxWaypoints);
  EXPECT_GT(p.waypoints.overflows(), 0u);
  EXPECT_EQ(field.path_to_source(fs.centre_of({1, 41}), p), PathStatus::kOk);  // 20 switchbacks fit
  EXPECT_STREQ(to_string(PathStatus::kTooManyWaypoints), "path needs too many waypoints");
}

TEST(Path, EveryLegSeesTheNextOnClutteredGrids) {
  // Narrow random gaps (radius 0) and end points at cell corners and edges, where a knight's move
  // from the exact point would cross other cells than from the cell's centre.
  std::mt19937 rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    OccupancyGrid g(40, 30, 0.1, {0, 0}, Cell::kFree);
    for (int r = 0; r < 30; ++r)
      for (int c = 0; c < 40; ++c)
        if (rng() % 100 < 25) g.set({c, r}, Cell::kOccupied);
    FreeSpace fs(g, 0.0);
    for (Connectivity conn : {Connectivity::k16, Connectivity::k8}) {
      DistanceField field(fs, conn);
      std::mt19937_64 pick(trial);
      const auto src = fs.sample(pick, 0);
      ASSERT_TRUE(src.has_value());
      ASSERT_TRUE(field.compute(*src));
      Path p;
      for (int k = 0; k < 30; ++k) {
        const CellIndex c = fs.cell_of(*fs.sample(pick, 0));
        const Vec2 corners[] = {{c.col * 0.1, c.row * 0.1}, {c.col * 0.1 + 0.0999, c.row * 0.1 + 0.0999},
                                {c.col * 0.1, c.row * 0.1 + 0.0999}, {c.col * 0.1 + 0.05, c.row * 0.1}};
        for (const Vec2 from : corners) {
          if (fs.cell_of(from) != c) continue;  // rounding put it in the next cell
          ASSERT_EQ(field.path_to_source(from, p), PathStatus::kOk);
          check_path(fs, p, from, *src);
          EXPECT_LE(p.length_m(), field.distance(from) + 0.1 * std::sqrt(2.0) + 1e-9);
        }
      }
    }
  }
}

TEST(Path, RealMapPathsAreDrivableAndShort) {
  if (!std::filesystem::exists("../shared/maps/willow-full.yaml")) GTEST_SKIP() << "../shared/maps is absent: real-map test skipped";
  auto m = load_map("../shared/maps/willow-full.yaml");
  ASSERT_TRUE(m.ok()) << m.error().message;
  FreeSpace fs(m.value().grid);
  DistanceField field(fs);
  std::mt19937_64 rng(8);
  Path p;
  for (int s = 0; s < 3; ++s) {
    const Vec2 src = *fs.sample(rng, 0);
    ASSERT_TRUE(field.compute(src));
    for (int k = 0; k < 50; ++k) {
      const Vec2 from = *fs.sample(rng, 0);
      ASSERT_EQ(field.path_to_source(from, p), PathStatus::kOk);
      const double len = check_path(fs, p, from, src);
      EXPECT_LE(len, field.distance(from) + 0.1 * std::sqrt(2.0));
      EXPECT_LT(p.waypoints.size(), 60u);
    }
  }
}

}  // namespace
}  // namespace commap::planning
