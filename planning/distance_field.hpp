// Travel distances over the free space: a field of shortest 8-connected path lengths (diagonals
// cost sqrt 2, no corner cutting: the moves FreeSpace's components use) from one source to every
// cell, and the shortest path from any cell back to the source, smoothed for driving. All buffers
// are allocated at construction for one free space; compute() and the path queries never allocate.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "planning/free_space.hpp"
#include "planning/path.hpp"

namespace commap::planning {

class DistanceField {
 public:
  // Integer move costs: 99 / 70 = 1.414286 is sqrt 2 within 5.1e-5 (relative), so distances are
  // exact sums (no floating-point drift) and Dijkstra can use a bucket queue.
  static constexpr std::uint32_t kStraightCost = 70;
  static constexpr std::uint32_t kDiagonalCost = 99;
  static constexpr std::uint32_t kUnreached = std::numeric_limits<std::uint32_t>::max();

  // Keeps a reference: `free_space` must outlive the field. Throws std::invalid_argument for a
  // free space of more than 43 million cells (costs would not fit 32 bits).
  explicit DistanceField(const FreeSpace& free_space);

  // Dijkstra from the source over the free space (Dial's bucket queue: O(cells)). False, and an
  // empty field, when the source is not in the free space. The Vec2 form keeps the exact point as
  // the end of paths; the cell form uses the cell's centre.
  bool compute(Vec2 source);
  bool compute(CellIndex source);
  bool valid() const { return valid_; }
  Vec2 source() const { return source_; }
  std::size_t reached_cells() const { return reached_; }

  // Move-cost units from the source's cell, or kUnreached (also outside the map).
  std::uint32_t cost(CellIndex c) const {
    return free_space_.in_bounds(c) ? cost_[padded(c)] : kUnreached;
  }
  // Metres along the shortest grid path between the centres of the source's cell and `c`'s;
  // +infinity when unreachable.
  double distance(CellIndex c) const {
    const std::uint32_t k = cost(c);
    return k == kUnreached ? std::numeric_limits<double>::infinity() : k * metres_per_cost_;
  }
  double distance(Vec2 p) const { return distance(free_space_.cell_of(p)); }

  // The shortest path from `from` to the field's source (descending the field from cell to
  // cell), string-pulled on the inflated grid: waypoints from `from` exactly to the source.
  PathStatus path_to_source(Vec2 from, Path& out);
  // The same path reversed: from the source to `to`.
  PathStatus path_from_source(Vec2 to, Path& out);

  const FreeSpace& free_space() const { return free_space_; }

 private:
  static constexpr std::uint32_t kBuckets = 128;  // > kDiagonalCost: one lap holds every queued cost
  std::size_t padded(CellIndex c) const {
    return static_cast<std::size_t>(c.row + 1) * static_cast<std::size_t>(pw_) + static_cast<std::size_t>(c.col + 1);
  }
  struct Entry {
    std::int32_t cell;
    std::int32_t next;  // next entry of the same bucket, or of the free list; -1 ends it
  };

  const FreeSpace& free_space_;
  int pw_ = 0;  // the buffers are padded by one blocked cell on each side: no bounds checks
  int ph_ = 0;
  double metres_per_cost_ = 0.0;
  // Per padded cell, bit k set when the move to neighbour offset_[k] is allowed (both cells free
  // and, for a diagonal, the two cells beside it): the search then reads one byte per cell.
  std::vector<std::uint8_t> moves_;
  std::array<std::int32_t, 8> offset_{};  // 4 straight neighbours, then 4 diagonal ones
  std::vector<std::uint32_t> cost_;      // per padded cell
  // Bucket queue with lazy deletion: a cell whose cost drops is queued again and its older
  // entry skipped when popped. A cell is queued at most once per neighbour (8 times), which
  // bounds the pool; popped entries are reused, so only a frontier's worth of it is touched.
  std::unique_ptr<Entry[]> pool_;
  std::size_t pool_size_ = 0;
  std::array<std::int32_t, kBuckets> head_{};
  std::vector<Vec2> raw_;                // the unsmoothed path, at most one point per free cell
  bool valid_ = false;
  Vec2 source_{};
  std::int32_t source_cell_ = -1;
  std::size_t reached_ = 0;
};

}  // namespace commap::planning
