// Grid line of sight, wall counts and clearance (see wall_count.hpp).
#include "planning/wall_count.hpp"

#include <algorithm>
#include <cmath>

#include "planning/grid_ray.hpp"

namespace commap::planning {

SegmentCrossing grid_segment_crossing(const OccupancyGrid& grid, Vec2 a, Vec2 b) {
  SegmentCrossing out;
  const WallWalk w = walk_wall_runs(
      grid.origin(), grid.resolution(), a, b, [&](CellIndex c) { return grid.at(c) == Cell::kOccupied; },
      [&](CellIndex) {
        ++out.walls;
        return true;
      });
  if (!w.complete) return SegmentCrossing{};
  out.valid = true;
  out.line_of_sight = !w.touched;
  return out;
}

namespace {

// Distance from p to the closed axis-aligned box [x0, x1] x [y0, y1] (0 inside).
double box_distance(Vec2 p, double x0, double y0, double x1, double y1) {
  const double dx = std::max({x0 - p.x, 0.0, p.x - x1});
  const double dy = std::max({y0 - p.y, 0.0, p.y - y1});
  return std::hypot(dx, dy);
}

}  // namespace

double grid_clearance(const OccupancyGrid& grid, Vec2 p, double max_range) {
  if (!(std::isfinite(p.x) && std::isfinite(p.y))) return 0.0;
  if (!(max_range > 0.0)) return 0.0;
  const double res = grid.resolution();
  const Vec2 o = grid.origin();
  const double x1 = o.x + grid.width_m(), y1 = o.y + grid.height_m();
  // Everything outside the map is an obstacle: the distance to it is the distance to the edge.
  double best = std::min({p.x - o.x, x1 - p.x, p.y - o.y, y1 - p.y});
  best = std::clamp(best, 0.0, max_range);
  if (best == 0.0) return 0.0;
  const int c0 = std::max(0, static_cast<int>(std::floor((p.x - best - o.x) / res)));
  const int c1 = std::min(grid.width() - 1, static_cast<int>(std::floor((p.x + best - o.x) / res)));
  const int r0 = std::max(0, static_cast<int>(std::floor((p.y - best - o.y) / res)));
  const int r1 = std::min(grid.height() - 1, static_cast<int>(std::floor((p.y + best - o.y) / res)));
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      if (grid.at({c, r}) != Cell::kOccupied) continue;
      const double bx = o.x + c * res, by = o.y + r * res;
      best = std::min(best, box_distance(p, bx, by, bx + res, by + res));
    }
  }
  return best;
}

}  // namespace commap::planning
