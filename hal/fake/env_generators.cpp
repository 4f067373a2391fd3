// Generators of the environments shipped in planning/envs: "office" (rooms off corridors) and
// "cluttered" (many small obstacles in the open), 80 m x 30 m at 0.1 m. They are part of the
// simulated world (`make envs` writes their output, which the environments test compares).
#include "hal/fake/env_generators.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "common/rng.hpp"

namespace commap::hal::fake {

using planning::Cell;
using planning::OccupancyGrid;
namespace {

constexpr int kWidth = 800;   // 80 m
constexpr int kHeight = 300;  // 30 m
constexpr double kRes = 0.1;
constexpr int kWall = 2;      // 0.2 m

// Integers and reals for the generators from the project's splitmix64 (common/rng.hpp).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() { return s_.next(); }
  // Uniform integer in [lo, hi] (the tiny modulo bias does not matter for a map).
  int range(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
  bool chance(int percent) { return range(0, 99) < percent; }

 private:
  SplitMix64 s_;
};

void fill(OccupancyGrid& g, int c0, int r0, int c1, int r1, Cell v) {
  for (int r = std::max(0, r0); r < std::min(g.height(), r1); ++r)
    for (int c = std::max(0, c0); c < std::min(g.width(), c1); ++c) g.set({c, r}, v);
}

void outer_walls(OccupancyGrid& g) {
  fill(g, 0, 0, g.width(), kWall, Cell::kOccupied);
  fill(g, 0, g.height() - kWall, g.width(), g.height(), Cell::kOccupied);
  fill(g, 0, 0, kWall, g.height(), Cell::kOccupied);
  fill(g, g.width() - kWall, 0, g.width(), g.height(), Cell::kOccupied);
}

// A band of rooms between two horizontal walls: rooms [r0, r1) in rows, partitioned along
// [s0, s1) in columns, each with a 1 m door in the wall on the corridor side (door_r0..+kWall).
void room_band(OccupancyGrid& g, Rng& rng, int s0, int s1, int r0, int r1, int door_r0, bool furnish) {
  int x = s0;
  int previous_room = -1;  // first column of the room to the left, for connecting doors
  while (x < s1) {
    int w = rng.chance(15) ? rng.range(100, 150) : rng.range(40, 85);  // a hall now and then
    if (s1 - (x + w + kWall) < 40) w = s1 - x;  // the last room takes the rest
    const int room0 = x, room1 = x + w;
    // The door to the corridor, clear of the partition walls.
    const int door = rng.range(room0 + 4, std::max(room0 + 4, room1 - 14));
    fill(g, door, door_r0, door + 10, door_r0 + kWall, Cell::kFree);
    // Now and then a door to the room on the left, too.
    if (previous_room >= 0 && rng.chance(30) && r1 - r0 > 24) {
      const int y = rng.range(r0 + 4, r1 - 14);
      fill(g, room0 - kWall, y, room0, y + 10, Cell::kFree);
    }
    // Desks in deep rooms: 1.6 m x 0.8 m, at least 1 m from every wall and 2 m from the door's.
    if (furnish && r1 - r0 > 60 && w >= 50) {
      const int desks = rng.range(0, 2 + w / 50);
      for (int k = 0; k < desks; ++k) {
        const bool door_below = door_r0 < r0;
        const int y_lo = door_below ? r0 + 20 : r0 + 10, y_hi = door_below ? r1 - 18 : r1 - 28;
        const int dx = rng.range(room0 + 10, room1 - 26), dy = rng.range(y_lo, std::max(y_lo, y_hi));
        fill(g, dx, dy, dx + 16, dy + 8, Cell::kOccupied);
      }
    }
    if (room1 < s1) fill(g, room1, r0, room1 + kWall, r1, Cell::kOccupied);
    previous_room = room0;
    x = room1 + kWall;
  }
}

// Is the cell centre (x, y) in metres inside the obstacle?
struct Blob {
  double x = 0, y = 0, radius = 0;  // bounding circle
  int kind = 0;                     // 0 disc, 1 rock (three discs), 2 box
  double px[3] = {}, py[3] = {}, pr[3] = {};
  double hw = 0, hh = 0;            // box half sides
  bool contains(double cx, double cy) const {
    if (kind == 2) return std::fabs(cx - x) <= hw && std::fabs(cy - y) <= hh;
    const int n = kind == 0 ? 1 : 3;
    for (int i = 0; i < n; ++i) {
      const double dx = cx - px[i], dy = cy - py[i];
      if (dx * dx + dy * dy <= pr[i] * pr[i]) return true;
    }
    return false;
  }
};

}  // namespace

OccupancyGrid generate_office() {
  OccupancyGrid g(kWidth, kHeight, kRes, {0.0, 0.0}, Cell::kFree);
  Rng rng(0x0ff1ce);
  outer_walls(g);
  // Bands from the bottom: rooms, corridor A, two rows of rooms back to back, corridor B, rooms.
  const int walls_at[] = {90, 117, 148, 179, 206};
  for (int r : walls_at) fill(g, 0, r, kWidth, r + kWall, Cell::kOccupied);
  // Corridor A is rows 92-117 (2.5 m), corridor B rows 181-206.
  const int b0 = 181;
  // Bottom and top rows of deep rooms.
  room_band(g, rng, kWall, kWidth - kWall, kWall, 90, 90, true);
  room_band(g, rng, kWall, kWidth - kWall, 208, kHeight - kWall, 206, true);
  // The middle block, cut by two cross corridors (2 m) that join corridors A and B.
  const int cross[] = {250, 530};
  int s0 = kWall;
  for (int k = 0; k <= 2; ++k) {
    const int s1 = k < 2 ? cross[k] - kWall : kWidth - kWall;
    room_band(g, rng, s0, s1, 119, 148, 117, false);
    room_band(g, rng, s0, s1, 150, 179, 179, false);
    if (k < 2) {
      fill(g, cross[k] - kWall, 117, cross[k], b0, Cell::kOccupied);
      fill(g, cross[k] + 20, 117, cross[k] + 20 + kWall, b0, Cell::kOccupied);
      fill(g, cross[k], 117, cross[k] + 20, b0, Cell::kFree);
      s0 = cross[k] + 20 + kWall;
    }
  }
  // Pillars along corridor A's and B's outer walls every 8 m: 0.3 m squares against the wall,
  // left out where a door is near (they would narrow it below what the robot passes).
  auto solid = [&](int c0, int c1, int r) {
    for (int c = c0; c < c1; ++c)
      if (g.at({c, r}) != Cell::kOccupied) return false;
    return true;
  };
  for (int x = 40; x < kWidth - 40; x += 80) {
    if (solid(x - 12, x + 15, 90)) fill(g, x, 92, x + 3, 95, Cell::kOccupied);
    if (solid(x - 12, x + 15, 207)) fill(g, x, 203, x + 3, 206, Cell::kOccupied);
  }
  return g;
}

OccupancyGrid generate_cluttered() {
  OccupancyGrid g(kWidth, kHeight, kRes, {0.0, 0.0}, Cell::kFree);
  Rng rng(0xc10773ed);
  outer_walls(g);
  std::vector<Blob> blobs;
  const double w = kWidth * kRes, h = kHeight * kRes;
  // Obstacles at least 0.9 m apart (bounding circles), so that the robot (0.36 m across) can pass
  // between any two, and 1.2 m from the outer walls: the free space stays connected.
  for (int attempt = 0; attempt < 40000 && blobs.size() < 420; ++attempt) {
    Blob b;
    b.x = rng.uniform(1.2, w - 1.2);
    b.y = rng.uniform(1.2, h - 1.2);
    const int pick = rng.range(0, 99);
    if (pick < 60) {
      b.kind = 0;
      b.px[0] = b.x;
      b.py[0] = b.y;
      b.pr[0] = rng.uniform(0.15, 0.6);
      b.radius = b.pr[0];
    } else if (pick < 85) {
      b.kind = 1;  // a rock or a bush: three overlapping discs
      b.radius = 0.0;
      for (int i = 0; i < 3; ++i) {
        b.pr[i] = rng.uniform(0.2, 0.45);
        b.px[i] = b.x + (i == 0 ? 0.0 : rng.uniform(-0.45, 0.45));
        b.py[i] = b.y + (i == 0 ? 0.0 : rng.uniform(-0.45, 0.45));
        b.radius = std::max(b.radius, std::hypot(b.px[i] - b.x, b.py[i] - b.y) + b.pr[i]);
      }
    } else {
      b.kind = 2;  // a crate or a low wall
      b.hw = rng.uniform(0.15, rng.chance(30) ? 1.5 : 0.6);
      b.hh = rng.uniform(0.15, 0.6);
      if (rng.chance(50)) std::swap(b.hw, b.hh);
      b.radius = std::hypot(b.hw, b.hh);
    }
    if (b.x - b.radius < 1.2 || b.x + b.radius > w - 1.2 || b.y - b.radius < 1.2 || b.y + b.radius > h - 1.2) {
      continue;
    }
    bool clear = true;
    for (const Blob& o : blobs) {
      const double gap = std::hypot(o.x - b.x, o.y - b.y) - o.radius - b.radius;
      if (gap < 0.9) {
        clear = false;
        break;
      }
    }
    if (clear) blobs.push_back(b);
  }
  for (const Blob& b : blobs) {
    const int c0 = static_cast<int>((b.x - b.radius) / kRes) - 1, c1 = static_cast<int>((b.x + b.radius) / kRes) + 1;
    const int r0 = static_cast<int>((b.y - b.radius) / kRes) - 1, r1 = static_cast<int>((b.y + b.radius) / kRes) + 1;
    for (int r = std::max(0, r0); r <= std::min(kHeight - 1, r1); ++r) {
      for (int c = std::max(0, c0); c <= std::min(kWidth - 1, c1); ++c) {
        if (b.contains((c + 0.5) * kRes, (r + 0.5) * kRes)) g.set({c, r}, Cell::kOccupied);
      }
    }
  }
  return g;
}

const std::vector<std::string>& generated_environment_names() {
  static const std::vector<std::string> names = {"office", "cluttered"};
  return names;
}

bool generate_environment(std::string_view name, OccupancyGrid& out) {
  if (name == "office") {
    out = generate_office();
    return true;
  }
  if (name == "cluttered") {
    out = generate_cluttered();
    return true;
  }
  return false;
}

}  // namespace commap::hal::fake
