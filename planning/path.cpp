// String pulling of grid paths into driving waypoints (see path.hpp).
#include "planning/path.hpp"

namespace commap::planning {

const char* to_string(PathStatus s) {
  switch (s) {
    case PathStatus::kOk: return "ok";
    case PathStatus::kNoField: return "no distance field (no free source)";
    case PathStatus::kStartNotFree: return "point not in the free space";
    case PathStatus::kUnreachable: return "unreachable from the source";
    case PathStatus::kTooManyWaypoints: return "path needs too many waypoints";
  }
  return "?";
}

bool smooth_path(const FreeSpace& free_space, std::span<const Vec2> points, Path& out) {
  out.waypoints.clear();
  if (points.empty()) return true;
  if (!out.waypoints.push_back(points[0])) return false;
  std::size_t anchor = 0;
  std::size_t i = 1;  // the farthest point known to be in sight of the anchor
  while (i + 1 < points.size()) {
    if (free_space.line_of_sight(points[anchor], points[i + 1])) {
      ++i;
    } else {
      if (!out.waypoints.push_back(points[i])) return false;
      anchor = i;
      ++i;  // consecutive points see each other, so the walk always advances
    }
  }
  if (points.size() > 1 && !out.waypoints.push_back(points.back())) return false;
  return true;
}

}  // namespace commap::planning
