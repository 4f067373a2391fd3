// Paths for driving: a short polyline of waypoints in the map frame, in fixed memory, and the
// string pulling that turns a grid path into one (drop every point the robot can skip while
// keeping line of sight on the inflated grid, so each leg stays in the free space).
#pragma once

#include <cstddef>
#include <span>

#include "common/fixed_vector.hpp"
#include "common/vec2.hpp"
#include "planning/free_space.hpp"

namespace commap::planning {

inline constexpr std::size_t kMaxWaypoints = 256;

struct Path {
  FixedVector<Vec2, kMaxWaypoints> waypoints;  // first is where the robot starts, last its goal

  double length_m() const {
    double sum = 0.0;
    for (std::size_t i = 1; i < waypoints.size(); ++i) sum += distance(waypoints[i - 1], waypoints[i]);
    return sum;
  }
};

enum class PathStatus {
  kOk,
  kNoField,            // the distance field has no source (never computed, or its source was not free)
  kStartNotFree,       // the path's end point is not in the free space
  kUnreachable,        // it is in another component than the field's source
  kTooManyWaypoints,   // the smoothed path needs more than kMaxWaypoints (out holds a prefix)
};
const char* to_string(PathStatus s);

// String pulling over `points` (consecutive points must see each other, as the cells of a grid
// path do): keeps the first and last point and, walking from the current anchor, adds the last
// point still in line of sight of it whenever the next one is not. Writes into `out` (cleared
// first); false if out is full before the end. Allocation-free.
bool smooth_path(const FreeSpace& free_space, std::span<const Vec2> points, Path& out);

}  // namespace commap::planning
