// Maps for the geometry and wall-count tests: hand-made layouts, random maps, and two
// references that know nothing of the code under test (dense sampling, exact per-cell clipping).
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "planning/occupancy_grid.hpp"

namespace commap::planning::testmaps {

inline void fill(OccupancyGrid& g, int c0, int r0, int c1, int r1, Cell v = Cell::kOccupied) {
  for (int r = r0; r < r1; ++r)
    for (int c = c0; c < c1; ++c) g.set({c, r}, v);
}

// Random rectangles of 1-12 cells a side plus scattered single cells, over free space.
inline OccupancyGrid random_map(std::uint64_t seed, int w = 80, int h = 60, double res = 0.1,
                                Vec2 origin = {0.0, 0.0}) {
  std::mt19937_64 rng(seed);
  OccupancyGrid g(w, h, res, origin, Cell::kFree);
  std::uniform_int_distribution<int> col(0, w - 1), row(0, h - 1), side(1, 12);
  for (int k = 0; k < 40; ++k) {
    const int c = col(rng), r = row(rng);
    fill(g, c, r, std::min(w, c + side(rng)), std::min(h, r + side(rng)));
  }
  for (int k = 0; k < 150; ++k) g.set({col(rng), row(rng)}, Cell::kOccupied);
  for (int k = 0; k < 30; ++k) g.set({col(rng), row(rng)}, Cell::kUnknown);
  return g;
}

// Runs of occupied cells hit by samples every `step` metres along the segment.
inline int sampled_walls(const OccupancyGrid& g, Vec2 a, Vec2 b, double step) {
  const int n = std::max(1, static_cast<int>(std::ceil(distance(a, b) / step)));
  int walls = 0;
  bool in = false;
  for (int i = 0; i <= n; ++i) {
    const Vec2 p = a + (static_cast<double>(i) / n) * (b - a);
    const bool occ = g.at(g.cell_of(p)) == Cell::kOccupied;
    if (occ && !in) ++walls;
    in = occ;
  }
  return walls;
}

struct ExactReference {
  bool line_of_sight = true;
  int walls = 0;
  double shortest_chord = 1e300;  // metres: the shortest non-zero piece of an occupied cell
};

// Clips the segment against every occupied cell (inside the map) and merges the pieces.
inline ExactReference exact_walls(const OccupancyGrid& g, Vec2 a, Vec2 b) {
  struct Iv { double t0, t1; };
  std::vector<Iv> ivs;
  const double len = distance(a, b);
  ExactReference out;
  for (int r = 0; r < g.height(); ++r) {
    for (int c = 0; c < g.width(); ++c) {
      if (g.at({c, r}) != Cell::kOccupied) continue;
      const double x0 = g.origin().x + c * g.resolution(), y0 = g.origin().y + r * g.resolution();
      const double lo[2] = {x0, y0}, hi[2] = {x0 + g.resolution(), y0 + g.resolution()};
      const double p[2] = {a.x, a.y}, d[2] = {b.x - a.x, b.y - a.y};
      double t0 = 0, t1 = 1;
      bool hit = true;
      for (int k = 0; k < 2 && hit; ++k) {
        if (d[k] == 0) {
          hit = p[k] >= lo[k] && p[k] <= hi[k];
          continue;
        }
        double ta = (lo[k] - p[k]) / d[k], tb = (hi[k] - p[k]) / d[k];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (!hit) continue;
      out.line_of_sight = false;
      if ((t1 - t0) * len > 1e-9) {
        ivs.push_back({t0, t1});
        out.shortest_chord = std::min(out.shortest_chord, (t1 - t0) * len);
      }
    }
  }
  std::sort(ivs.begin(), ivs.end(), [](Iv x, Iv y) { return x.t0 < y.t0; });
  double end = -1;
  const double eps = len > 0 ? 1e-9 / len : 0;
  for (const Iv& iv : ivs) {
    if (iv.t0 > end + eps) ++out.walls;
    end = std::max(end, iv.t1);
  }
  return out;
}

}  // namespace commap::planning::testmaps
