// Travel distances over the free space: a field of shortest grid-path lengths from one source to
// every cell, and the shortest path from any cell back to the source, smoothed for driving. Moves
// go to the 8 neighbours (diagonals cost sqrt 2, no corner cutting) and, by default, also to the
// 8 knight's-move cells (cost sqrt 5), which brings distances within 2.8 % of the Euclidean
// length in the open instead of 8.2 %. A move is allowed when every cell the straight segment
// between the two centres passes through is in the free space, so the reachable cells are exactly
// FreeSpace's components. All buffers are allocated at construction for one free space;
// compute() and the path queries never allocate. One field per thread (paths use its scratch).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "common/result.hpp"
#include "planning/free_space.hpp"
#include "planning/path.hpp"

namespace commap::planning {

enum class Connectivity { k8, k16 };

class DistanceField {
 public:
  // Integer move costs, so distances are exact sums (no floating-point drift) and Dijkstra can
  // use a bucket queue. 8-connected: 99 / 70 is sqrt 2 within 5.1e-5 (relative). 16-connected:
  // 198 / 140 and 313 / 140 are sqrt 2 and sqrt 5 within 1.6e-4.
  struct MoveCosts {
    std::uint32_t straight;
    std::uint32_t diagonal;
    std::uint32_t knight;  // (2, 1) moves; unused when 8-connected
  };
  static constexpr MoveCosts kCosts8{70, 99, 0};
  static constexpr MoveCosts kCosts16{140, 198, 313};
  static constexpr std::uint32_t kUnreached = std::numeric_limits<std::uint32_t>::max();

  // Whether `free_space` is small enough that a path's cost fits 32 bits (13 million free cells
  // at 16-connected, 43 million at 8-connected): an Error naming its size when not. A map from
  // outside (the loader allows 2^26 cells) is checked with this, or built with create().
  static Status check(const FreeSpace& free_space, Connectivity connectivity = Connectivity::k16);
  // The field, or check()'s Error.
  static Result<std::unique_ptr<DistanceField>> create(const FreeSpace& free_space,
                                                       Connectivity connectivity = Connectivity::k16);

  // Keeps a reference: `free_space` must outlive the field. Precondition: check() passes; a free
  // space that fails it is a broken invariant of the caller and aborts with check()'s message
  // (costs would wrap). Code that takes a map from outside calls check() or create() first.
  explicit DistanceField(const FreeSpace& free_space, Connectivity connectivity = Connectivity::k16);

  Connectivity connectivity() const { return connectivity_; }
  const MoveCosts& costs() const { return costs_; }

  // Dijkstra from the source over the free space (Dial's bucket queue: O(cells)). False, and an
  // empty field, when the source is not in the free space. The Vec2 form keeps the exact point as
  // the end of paths; the cell form uses the cell's centre.
  bool compute(Vec2 source);
  bool compute(CellIndex source);
  // The same field, settled only as far as paths ask: path_to_source(from) goes on with the
  // search until from's cell is settled (every cell nearer the source is then exact, which is
  // all a path descends through), so a path to a goal nearby costs the cells nearer than its
  // start, not the whole map. The paths are the ones compute() gives. cost(), distance() and
  // reached_cells() see only the cells settled so far: use compute() for the whole field.
  bool start(Vec2 source);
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
  static constexpr std::uint32_t kBuckets = 512;  // > every move cost: one lap holds every queued cost
  static constexpr int kPad = 2;                  // knight moves reach two cells away
  std::size_t padded(CellIndex c) const {
    return static_cast<std::size_t>(c.row + kPad) * static_cast<std::size_t>(pw_) + static_cast<std::size_t>(c.col + kPad);
  }
  struct Entry {
    std::int32_t cell;
    std::int32_t next;  // next entry of the same bucket, or of the free list; -1 ends it
  };

  const FreeSpace& free_space_;
  Connectivity connectivity_;
  MoveCosts costs_;
  int pw_ = 0;  // the buffers are padded by two blocked cells on each side: no bounds checks
  int ph_ = 0;
  double metres_per_cost_ = 0.0;
  // Per padded cell, bit k set when move k (to offset_[k], costing step_[k]) is allowed: the
  // search then reads two bytes per cell instead of testing up to four cells per move.
  std::vector<std::uint16_t> moves_;
  std::array<std::int32_t, 16> offset_{};
  std::array<std::uint32_t, 16> step_{};
  std::vector<std::uint32_t> cost_;      // per padded cell
  // Bucket queue with lazy deletion: a cell whose cost drops is queued again and its older
  // entry skipped when popped. A cell is queued at most once per neighbour (16 times), which
  // bounds the pool; popped entries are reused, so only a frontier's worth of it is touched.
  std::unique_ptr<Entry[]> pool_;
  std::size_t pool_size_ = 0;
  std::array<std::int32_t, kBuckets> head_{};
  std::vector<Vec2> raw_;                // the unsmoothed path, at most one point per free cell
  bool valid_ = false;
  Vec2 source_{};
  std::int32_t source_cell_ = -1;
  std::size_t reached_ = 0;
  // The search's state between start() and the paths that settle it further.
  std::int32_t used_ = 0;        // entries handed out from the pool so far
  std::int32_t free_list_ = -1;  // popped entries, reused first
  std::size_t queued_ = 0;       // entries in the buckets, stale ones included
  std::uint32_t current_ = 0;    // the bucket being popped: every cost below it is final

  bool begin(CellIndex source);
  void push(std::int32_t cell, std::uint32_t d);
  // Settles cells in order of cost until `stop` (a padded index; -1 for none) is settled or the
  // queue is empty.
  void settle(std::int32_t stop);
};

}  // namespace commap::planning
