// The grid view of the geometry queries: line of sight, walls crossed by a segment, clearance and
// footprint checks, computed on the cells of an occupancy grid along the exact traversal of
// planning/grid_ray.hpp. Allocation-free; planning/geometry.hpp answers the same with FCL.
#pragma once

#include "common/vec2.hpp"
#include "planning/occupancy_grid.hpp"

namespace commap::planning {

// The TurtleBot 2 footprint: a disc of this radius (metres).
inline constexpr double kFootprintRadius = 0.18;

// What a straight segment meets. Obstacles are occupied cells and everything outside the map
// (OccupancyGrid::at reads it as occupied); unknown cells are not obstacles here (they are not
// free space either: see planning/free_space.hpp).
struct SegmentCrossing {
  bool valid = false;          // false for NaN/infinite/absurdly far points (then sight is false)
  bool line_of_sight = false;  // no obstacle touches the segment (closed cells)
  int walls = 0;               // maximal runs of obstacle of non-zero length along the segment
};

// Both queries in one traversal. Symmetric by construction: the segment is always walked from
// its lexicographically smaller endpoint (x, then y), so (a, b) and (b, a) give the same answer
// exactly (the seed authors' Bresenham lines were not symmetric, so they took the larger count
// of the two directions; we need no such rule).
SegmentCrossing grid_segment_crossing(const OccupancyGrid& grid, Vec2 a, Vec2 b);

inline bool grid_line_of_sight(const OccupancyGrid& grid, Vec2 a, Vec2 b) {
  return grid_segment_crossing(grid, a, b).line_of_sight;
}
inline int grid_wall_count(const OccupancyGrid& grid, Vec2 a, Vec2 b) {
  return grid_segment_crossing(grid, a, b).walls;
}

// Distance from p to the nearest obstacle (0 inside one), capped at max_range: cells within
// max_range are searched, so the cost grows with (max_range / resolution)^2.
double grid_clearance(const OccupancyGrid& grid, Vec2 p, double max_range);

// True when a disc of `radius` at p meets no obstacle (touching at exactly `radius` is allowed).
inline bool grid_footprint_free(const OccupancyGrid& grid, Vec2 p, double radius = kFootprintRadius) {
  return grid_clearance(grid, p, radius) >= radius;
}

}  // namespace commap::planning
