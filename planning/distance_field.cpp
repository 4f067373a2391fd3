// Distance fields by Dijkstra with Dial's bucket queue (integer move costs, a ring of buckets of
// entries from a preallocated pool, lazy deletion), and path extraction by descending the field.
#include "planning/distance_field.hpp"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace commap::planning {

namespace {

// A path visits each free cell at most once, so fewer free cells than this bound every cost
// below kUnreached.
std::size_t max_free_cells(Connectivity connectivity) {
  const auto& c = connectivity == Connectivity::k16 ? DistanceField::kCosts16 : DistanceField::kCosts8;
  return DistanceField::kUnreached / std::max(c.diagonal, c.knight);
}

}  // namespace

Status DistanceField::check(const FreeSpace& free_space, Connectivity connectivity) {
  if (free_space.free_cells() < max_free_cells(connectivity)) return Done{};
  return Error{"the map's free space of " + std::to_string(free_space.free_cells()) + " cells is more than the " +
               std::to_string(max_free_cells(connectivity) - 1) +
               " that 32-bit travel costs allow (a coarser resolution or a smaller map)"};
}

Result<std::unique_ptr<DistanceField>> DistanceField::create(const FreeSpace& free_space, Connectivity connectivity) {
  if (Status st = check(free_space, connectivity); !st) return st.error();
  return std::make_unique<DistanceField>(free_space, connectivity);
}

DistanceField::DistanceField(const FreeSpace& free_space, Connectivity connectivity)
    : free_space_(free_space), connectivity_(connectivity),
      costs_(connectivity == Connectivity::k16 ? kCosts16 : kCosts8),
      pw_(free_space.width() + 2 * kPad), ph_(free_space.height() + 2 * kPad),
      metres_per_cost_(free_space.resolution() / costs_.straight) {
  // Broken invariant: the caller skipped check() (or create()) on a map from outside. A map is
  // user input, but check() and create() are where it is refused; past them costs would wrap.
  if (Status st = check(free_space, connectivity); !st) {
    std::fprintf(stderr, "DistanceField: %s; the caller did not check() it\n", st.error().message.c_str());
    std::abort();
  }
  // The moves: 4 straight, 4 diagonal, then 8 knight's moves. Each lists the cells between its
  // two centres that the segment passes through (the cells a grid traversal visits), which must
  // be free too: none for a straight step, the two side cells for a diagonal (no corner
  // cutting), two for a knight's move ((2, 1) passes (1, 0) and (1, 1)).
  struct Move { int dc, dr; int via[2][2]; int n_via; std::uint32_t cost; };
  const std::uint32_t s = costs_.straight, d = costs_.diagonal, k = costs_.knight;
  const Move all[16] = {
      {1, 0, {}, 0, s}, {-1, 0, {}, 0, s}, {0, 1, {}, 0, s}, {0, -1, {}, 0, s},
      {1, 1, {{1, 0}, {0, 1}}, 2, d}, {-1, 1, {{-1, 0}, {0, 1}}, 2, d},
      {1, -1, {{1, 0}, {0, -1}}, 2, d}, {-1, -1, {{-1, 0}, {0, -1}}, 2, d},
      {2, 1, {{1, 0}, {1, 1}}, 2, k}, {2, -1, {{1, 0}, {1, -1}}, 2, k},
      {-2, 1, {{-1, 0}, {-1, 1}}, 2, k}, {-2, -1, {{-1, 0}, {-1, -1}}, 2, k},
      {1, 2, {{0, 1}, {1, 1}}, 2, k}, {-1, 2, {{0, 1}, {-1, 1}}, 2, k},
      {1, -2, {{0, -1}, {1, -1}}, 2, k}, {-1, -2, {{0, -1}, {-1, -1}}, 2, k},
  };
  const int n_moves = connectivity == Connectivity::k16 ? 16 : 8;
  for (int m = 0; m < 16; ++m) {
    offset_[static_cast<std::size_t>(m)] = all[m].dr * pw_ + all[m].dc;
    step_[static_cast<std::size_t>(m)] = all[m].cost;
  }
  const std::size_t n = static_cast<std::size_t>(pw_) * static_cast<std::size_t>(ph_);
  moves_.assign(n, 0);
  for (int r = 0; r < free_space.height(); ++r) {
    for (int c = 0; c < free_space.width(); ++c) {
      if (!free_space.is_free(CellIndex{c, r})) continue;
      std::uint16_t bits = 0;
      for (int m = 0; m < n_moves; ++m) {
        bool ok = free_space.is_free(CellIndex{c + all[m].dc, r + all[m].dr});
        for (int v = 0; v < all[m].n_via && ok; ++v) ok = free_space.is_free(CellIndex{c + all[m].via[v][0], r + all[m].via[v][1]});
        if (ok) bits = static_cast<std::uint16_t>(bits | (1u << m));
      }
      moves_[padded({c, r})] = bits;
    }
  }
  cost_.assign(n, kUnreached);
  // Left uninitialised on purpose: pages of the pool that are never used are never touched.
  pool_size_ = static_cast<std::size_t>(n_moves) * free_space.free_cells() + 1;
  pool_.reset(new Entry[pool_size_]);
  head_.fill(-1);
  raw_.resize(free_space.free_cells() + 2);  // the cells of a path, and its two exact ends
}

bool DistanceField::compute(Vec2 source) {
  if (!compute(free_space_.cell_of(source))) return false;
  source_ = source;
  return true;
}

bool DistanceField::compute(CellIndex source) {
  if (!begin(source)) return false;
  settle(-1);
  return true;
}

bool DistanceField::start(Vec2 source) {
  if (!begin(free_space_.cell_of(source))) return false;
  source_ = source;
  return true;
}

bool DistanceField::begin(CellIndex source) {
  std::fill(cost_.begin(), cost_.end(), kUnreached);
  head_.fill(-1);
  valid_ = false;
  reached_ = 0;
  source_cell_ = -1;
  used_ = 0;
  free_list_ = -1;
  queued_ = 0;
  current_ = 0;
  if (!free_space_.is_free(source)) return false;
  valid_ = true;
  source_ = free_space_.centre_of(source);
  source_cell_ = static_cast<std::int32_t>(padded(source));
  cost_[static_cast<std::size_t>(source_cell_)] = 0;
  push(source_cell_, 0);
  return true;
}

void DistanceField::push(std::int32_t cell, std::uint32_t d) {
  Entry* pool = pool_.get();
  std::int32_t e = free_list_;
  if (e >= 0) free_list_ = pool[e].next;
  else e = used_++;
  std::int32_t& h = head_[d % kBuckets];
  pool[e] = {cell, h};
  h = e;
  ++queued_;
}

void DistanceField::settle(std::int32_t stop) {
  const std::uint16_t* moves = moves_.data();
  const std::int32_t* off = offset_.data();
  const std::uint32_t* step = step_.data();
  std::uint32_t* cost = cost_.data();
  Entry* pool = pool_.get();
  while (queued_ > 0) {
    // Every queued key lies in [current, current + the largest move cost], and the ring is longer
    // than that, so a bucket never mixes laps.
    std::int32_t e;
    while ((e = head_[current_ % kBuckets]) < 0) ++current_;
    const std::int32_t b = pool[e].cell;
    head_[current_ % kBuckets] = pool[e].next;
    pool[e].next = free_list_;
    free_list_ = e;
    --queued_;
    if (cost[b] != current_) continue;  // stale: the cell was reached more cheaply since
    ++reached_;
    const unsigned m = moves[b];
    for (int k = 0; k < 16; ++k) {
      if (!(m & (1u << k))) continue;
      const std::int32_t n = b + off[k];
      const std::uint32_t d = current_ + step[k];
      if (d < cost[n]) {
        cost[n] = d;
        push(n, d);
      }
    }
    if (b == stop) return;
  }
}

PathStatus DistanceField::path_to_source(Vec2 from, Path& out) {
  out.waypoints.clear();
  if (!valid_) return PathStatus::kNoField;
  const CellIndex start = free_space_.cell_of(from);
  if (!free_space_.is_free(start)) return PathStatus::kStartNotFree;
  std::int32_t cell = static_cast<std::int32_t>(padded(start));
  // A field from start() settles on demand; one from compute() has nothing left queued. Costs
  // up to the bucket being popped are final (later pops are dearer, and so is all they relax),
  // and a descent visits only cells cheaper than its start.
  if (queued_ > 0 && cost_[static_cast<std::size_t>(cell)] > current_) settle(cell);
  if (cost_[static_cast<std::size_t>(cell)] == kUnreached) return PathStatus::kUnreachable;

  const std::int32_t w = pw_;
  auto centre = [&](std::int32_t p) { return free_space_.centre_of({p % w - kPad, p / w - kPad}); };
  // Each step goes to a neighbour the field says lies on a shortest path (cost + move == own
  // cost), preferring the one nearest the source; costs fall strictly, so this ends at the source
  // after at most one step per free cell. The points are the exact end points and every cell's
  // centre in between, its own cell's centre included: the segment between the centres of a move
  // passes only cells the move requires free, and a point sees its own cell's centre, so each
  // point sees the next (a knight's move from a cell's corner would not), as string pulling needs.
  std::size_t n = 0;
  raw_[n++] = from;
  raw_[n++] = centre(cell);
  while (cost_[static_cast<std::size_t>(cell)] != 0) {
    const std::uint32_t here = cost_[static_cast<std::size_t>(cell)];
    std::int32_t best = -1;
    std::uint32_t best_cost = kUnreached;
    // Moves are symmetric: a move allowed from here is allowed back.
    for (unsigned m = moves_[static_cast<std::size_t>(cell)]; m != 0; m &= m - 1) {
      const int k = std::countr_zero(m);
      const std::int32_t nb = cell + offset_[static_cast<std::size_t>(k)];
      const std::uint32_t c = cost_[static_cast<std::size_t>(nb)];
      if (c != kUnreached && c + step_[static_cast<std::size_t>(k)] == here && c < best_cost) {
        best = nb;
        best_cost = c;
      }
    }
    if (best < 0) return PathStatus::kUnreachable;  // cannot happen for a field computed here
    cell = best;
    raw_[n++] = centre(cell);
  }
  raw_[n++] = source_;
  if (!smooth_path(free_space_, std::span<const Vec2>(raw_.data(), n), out)) return PathStatus::kTooManyWaypoints;
  return PathStatus::kOk;
}

PathStatus DistanceField::path_from_source(Vec2 to, Path& out) {
  const PathStatus s = path_to_source(to, out);
  if (s == PathStatus::kOk) std::reverse(out.waypoints.begin(), out.waypoints.end());
  return s;
}

}  // namespace commap::planning
