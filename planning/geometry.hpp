// Collision geometry of a map with FCL: the occupied cells merged into rectangles, held in FCL's
// dynamic AABB tree, answering line of sight, walls crossed, clearance and footprint checks.
// Built once from a grid; queries never allocate. The grid view (wall_count.hpp) must agree.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/vec2.hpp"
#include "planning/occupancy_grid.hpp"
#include "planning/wall_count.hpp"

namespace commap::planning {

// An axis-aligned rectangle in the map frame (metres), closed.
struct Rect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// Occupied cells merged into rectangles: runs of occupied cells along each row, and a run is
// merged with the identical run (same first and last column) of the row below. Exact cover, no
// overlaps.
std::vector<Rect> merge_occupied_cells(const OccupancyGrid& grid);

struct GeometryOptions {
  enum class Segments {
    // Walk FCL's AABB tree with the segment itself (slab test at every node): visits only the
    // nodes the segment passes through. The default, and the fast one.
    kRayThroughTree,
    // FCL's broadphase query (DynamicAABBTreeCollisionManager::collide) with the axis-aligned
    // box of each piece of the segment, candidates then clipped exactly. Kept for comparison
    // (tools/bench/bench_geometry.cpp): a diagonal segment's box takes in much of the map.
    kBroadphaseChunks,
  };
  Segments segments = Segments::kRayThroughTree;
  // For kBroadphaseChunks: pieces of at most this length.
  double chunk_length_m = 2.0;
};

class Geometry {
 public:
  explicit Geometry(const OccupancyGrid& grid, GeometryOptions options = {});
  ~Geometry();
  Geometry(const Geometry&) = delete;
  Geometry& operator=(const Geometry&) = delete;
  Geometry(Geometry&&) noexcept;
  Geometry& operator=(Geometry&&) noexcept;

  // Rectangles of occupied space (the frame that stands for "outside the map" is not included).
  const std::vector<Rect>& rects() const;
  Rect map_bounds() const;

  // Same meaning as grid_segment_crossing (wall_count.hpp): obstacles are occupied cells and the
  // outside of the map; a wall is a maximal run of obstacle of non-zero length along the segment
  // (intervals of the segment inside rectangles, merged where they overlap or touch); symmetric
  // by construction (walked from the lexicographically smaller endpoint).
  SegmentCrossing segment_crossing(Vec2 a, Vec2 b) const;
  bool line_of_sight(Vec2 a, Vec2 b) const;  // stops at the first obstacle
  int wall_count(Vec2 a, Vec2 b) const { return segment_crossing(a, b).walls; }

  // Distance from p to the nearest obstacle (0 inside one); exact, not capped.
  double clearance(Vec2 p) const;
  // A disc of `radius` at p meets no obstacle (touching at exactly `radius` is allowed).
  bool footprint_free(Vec2 p, double radius = kFootprintRadius) const;

  // Not thread-safe: the query objects are reused. Use one Geometry per thread. A moved-from
  // Geometry may only be destroyed or assigned to.
 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace commap::planning
