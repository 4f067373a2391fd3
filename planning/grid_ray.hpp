// Exact grid traversal (Amanatides-Woo): every cell of a grid that a straight segment between two
// map-frame points passes through, in order from the first point to the second. Header-only,
// allocation-free; used for line of sight, wall counts and path smoothing.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <type_traits>
#include <utility>

#include "common/vec2.hpp"
#include "planning/occupancy_grid.hpp"

namespace commap::planning {

// Which cells are visited, precisely:
// - the first cell is the one containing `a` (floor of its grid coordinates), the last the one
//   containing `b`; each step moves to a 4-neighbour, so the visited cells form a 4-connected
//   set and a segment can never slip between two cells that touch only at a corner;
// - when the segment passes exactly through a cell corner, both side cells are visited (the one
//   across the vertical grid line first, then the one across the horizontal line), then the
//   diagonal cell: a "supercover" at exact corners, so a diagonal wall of cells blocks sight;
// - a segment lying exactly on a grid line visits the cells on its right/upper side (the same
//   floor convention as OccupancyGrid::cell_of).
// Cells may lie outside the grid's bounds (the caller decides what that means; OccupancyGrid::at
// reads them as occupied). The number of visited cells is exactly
// 1 + |col(b) - col(a)| + |row(b) - row(a)| plus one per exact corner, whatever rounding does
// near ties (counters, not floating-point crossings, end the walk).
//
// `visit(CellIndex)` or `visit(CellIndex, bool corner_side)` returns bool (false stops the
// traversal) or void; corner_side is true for the two side cells of an exact corner (the segment
// touches them in a single point: they matter for sight, not for the length of a wall run). Returns false if the
// visitor stopped it or the points are not usable (NaN, infinite, or beyond +-2^30 cells; nothing
// is visited then), true when every cell was visited.
template <class Visit>
bool traverse_segment(Vec2 origin, double resolution, Vec2 a, Vec2 b, Visit&& visit) {
  constexpr double kLimit = 1073741824.0;  // 2^30 cells: keeps every index within int
  const double ax = (a.x - origin.x) / resolution, ay = (a.y - origin.y) / resolution;
  const double bx = (b.x - origin.x) / resolution, by = (b.y - origin.y) / resolution;
  // Written so that NaN fails the test too.
  if (!(std::fabs(ax) < kLimit && std::fabs(ay) < kLimit && std::fabs(bx) < kLimit &&
        std::fabs(by) < kLimit)) {
    return false;
  }
  // `side` marks the two side cells of an exact corner: the segment only touches them at a point.
  auto call = [&visit](CellIndex c, bool side) -> bool {
    if constexpr (std::is_invocable_v<Visit&, CellIndex, bool>) {
      using R = std::invoke_result_t<Visit&, CellIndex, bool>;
      if constexpr (std::is_void_v<R>) {
        visit(c, side);
        return true;
      } else {
        return static_cast<bool>(visit(c, side));
      }
    } else {
      using R = std::invoke_result_t<Visit&, CellIndex>;
      if constexpr (std::is_void_v<R>) {
        visit(c);
        return true;
      } else {
        return static_cast<bool>(visit(c));
      }
    }
  };

  CellIndex c{static_cast<int>(std::floor(ax)), static_cast<int>(std::floor(ay))};
  const CellIndex end{static_cast<int>(std::floor(bx)), static_cast<int>(std::floor(by))};
  const int step_x = end.col > c.col ? 1 : -1;
  const int step_y = end.row > c.row ? 1 : -1;
  int left_x = std::abs(end.col - c.col);  // steps still to take along each axis
  int left_y = std::abs(end.row - c.row);

  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double dx = bx - ax, dy = by - ay;
  // Parameter t in [0, 1] along the segment at which the next vertical (x) or horizontal (y)
  // grid line is crossed, and how much t grows from one line to the next.
  double t_max_x = kInf, t_delta_x = kInf, t_max_y = kInf, t_delta_y = kInf;
  if (left_x > 0) {
    t_delta_x = 1.0 / std::fabs(dx);
    t_max_x = (step_x > 0 ? (std::floor(ax) + 1.0 - ax) : (ax - std::floor(ax))) * t_delta_x;
  }
  if (left_y > 0) {
    t_delta_y = 1.0 / std::fabs(dy);
    t_max_y = (step_y > 0 ? (std::floor(ay) + 1.0 - ay) : (ay - std::floor(ay))) * t_delta_y;
  }

  if (!call(c, false)) return false;
  while (left_x > 0 || left_y > 0) {
    // The step counters, not the floating-point crossings, decide when an axis is done: rounding
    // can never make the traversal overshoot the end cell or loop.
    if (left_x > 0 && left_y > 0 && t_max_x == t_max_y) {
      // Exactly through a corner: both side cells, then the diagonal one.
      if (!call(CellIndex{c.col + step_x, c.row}, true)) return false;
      if (!call(CellIndex{c.col, c.row + step_y}, true)) return false;
      c.col += step_x;
      c.row += step_y;
      --left_x;
      --left_y;
      t_max_x += t_delta_x;
      t_max_y += t_delta_y;
    } else if (left_y == 0 || (left_x > 0 && t_max_x < t_max_y)) {
      c.col += step_x;
      --left_x;
      t_max_x += t_delta_x;
    } else {
      c.row += step_y;
      --left_y;
      t_max_y += t_delta_y;
    }
    if (!call(c, false)) return false;
  }
  return true;
}

// The same on a grid's frame.
template <class Visit>
bool traverse_segment(const OccupancyGrid& grid, Vec2 a, Vec2 b, Visit&& visit) {
  return traverse_segment(grid.origin(), grid.resolution(), a, b, std::forward<Visit>(visit));
}

// The one wall walk (grid wall counts, wall pieces crossed, the realistic signal's wall loss):
// the maximal runs of wall cells of non-zero length along a-b. The segment is walked from its
// lexicographically smaller end (x, then y), so (a, b) and (b, a) meet the same runs in the same
// order. A cell touched only at a corner neither starts nor ends a run (the cells before and
// after it decide), but it does block sight.
// is_wall(CellIndex) -> bool for every cell visited; on_run(CellIndex first_cell) -> bool at the
// start of each run (false stops the walk).
struct WallWalk {
  bool complete = false;  // every cell visited (false: unusable points, or on_run stopped it)
  bool touched = false;   // some visited cell was a wall, corner touches included (no sight)
};
template <class IsWall, class OnRun>
WallWalk walk_wall_runs(Vec2 origin, double resolution, Vec2 a, Vec2 b, IsWall&& is_wall, OnRun&& on_run) {
  if (b.x < a.x || (b.x == a.x && b.y < a.y)) std::swap(a, b);
  WallWalk out;
  bool in_wall = false;
  out.complete = traverse_segment(origin, resolution, a, b, [&](CellIndex c, bool corner_side) -> bool {
    const bool wall = is_wall(c);
    out.touched = out.touched || wall;
    if (corner_side) return true;
    const bool starts = wall && !in_wall;
    in_wall = wall;
    return !starts || on_run(c);
  });
  return out;
}

}  // namespace commap::planning
