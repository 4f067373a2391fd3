// Distance fields by Dijkstra with Dial's bucket queue (integer move costs, a ring of buckets of
// entries from a preallocated pool, lazy deletion), and path extraction by descending the field.
#include "planning/distance_field.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace commap::planning {

DistanceField::DistanceField(const FreeSpace& free_space)
    : free_space_(free_space), pw_(free_space.width() + 2), ph_(free_space.height() + 2),
      metres_per_cost_(free_space.resolution() / kStraightCost) {
  // A path visits each free cell at most once, so this bounds every cost below kUnreached.
  if (free_space.free_cells() >= kUnreached / kDiagonalCost) {
    throw std::invalid_argument("DistanceField: free space of " + std::to_string(free_space.free_cells()) +
                                " cells is too large for 32-bit travel costs");
  }
  const std::size_t n = static_cast<std::size_t>(pw_) * static_cast<std::size_t>(ph_);
  const std::int32_t w = pw_;
  offset_ = {1, -1, w, -w, w + 1, w - 1, -w + 1, -w - 1};
  const int dc[8] = {1, -1, 0, 0, 1, -1, 1, -1}, dr[8] = {0, 0, 1, -1, 1, 1, -1, -1};
  moves_.assign(n, 0);
  for (int r = 0; r < free_space.height(); ++r) {
    for (int c = 0; c < free_space.width(); ++c) {
      if (!free_space.is_free(CellIndex{c, r})) continue;
      std::uint8_t m = 0;
      for (int k = 0; k < 8; ++k) {
        const bool ok = free_space.is_free(CellIndex{c + dc[k], r + dr[k]}) &&
                        (k < 4 || (free_space.is_free(CellIndex{c + dc[k], r}) && free_space.is_free(CellIndex{c, r + dr[k]})));
        if (ok) m = static_cast<std::uint8_t>(m | (1u << k));
      }
      moves_[padded({c, r})] = m;
    }
  }
  cost_.assign(n, kUnreached);
  // Left uninitialised on purpose: pages of the pool that are never used are never touched.
  pool_size_ = 8 * free_space.free_cells() + 1;
  pool_.reset(new Entry[pool_size_]);
  head_.fill(-1);
  raw_.resize(free_space.free_cells() + 2);
}

bool DistanceField::compute(Vec2 source) {
  if (!compute(free_space_.cell_of(source))) return false;
  source_ = source;
  return true;
}

bool DistanceField::compute(CellIndex source) {
  std::fill(cost_.begin(), cost_.end(), kUnreached);
  head_.fill(-1);
  valid_ = false;
  reached_ = 0;
  source_cell_ = -1;
  if (!free_space_.is_free(source)) return false;
  valid_ = true;
  source_ = free_space_.centre_of(source);
  source_cell_ = static_cast<std::int32_t>(padded(source));

  const std::uint8_t* moves = moves_.data();
  const std::int32_t* off = offset_.data();
  std::uint32_t* cost = cost_.data();

  Entry* pool = pool_.get();
  std::int32_t used = 0;        // entries handed out from the pool so far
  std::int32_t free_list = -1;  // popped entries, reused first
  std::size_t queued = 0;       // entries in the buckets, stale ones included
  auto push = [&](std::int32_t cell, std::uint32_t d) {
    std::int32_t e = free_list;
    if (e >= 0) free_list = pool[e].next;
    else e = used++;
    std::int32_t& h = head_[d % kBuckets];
    pool[e] = {cell, h};
    h = e;
    ++queued;
  };
  auto relax = [&](std::int32_t n, std::uint32_t d) {
    if (d < cost[n]) {
      cost[n] = d;
      push(n, d);
    }
  };
  cost[source_cell_] = 0;
  push(source_cell_, 0);
  std::uint32_t current = 0;
  while (queued > 0) {
    // Every queued key lies in [current, current + kDiagonalCost], so a bucket never mixes laps.
    std::int32_t e;
    while ((e = head_[current % kBuckets]) < 0) ++current;
    const std::int32_t b = pool[e].cell;
    head_[current % kBuckets] = pool[e].next;
    pool[e].next = free_list;
    free_list = e;
    --queued;
    if (cost[b] != current) continue;  // stale: the cell was reached more cheaply since
    ++reached_;
    const unsigned m = moves[b];
    const std::uint32_t straight = current + kStraightCost, diagonal = current + kDiagonalCost;
    if (m & 0x01u) relax(b + off[0], straight);
    if (m & 0x02u) relax(b + off[1], straight);
    if (m & 0x04u) relax(b + off[2], straight);
    if (m & 0x08u) relax(b + off[3], straight);
    if (m & 0x10u) relax(b + off[4], diagonal);
    if (m & 0x20u) relax(b + off[5], diagonal);
    if (m & 0x40u) relax(b + off[6], diagonal);
    if (m & 0x80u) relax(b + off[7], diagonal);
  }
  return true;
}

PathStatus DistanceField::path_to_source(Vec2 from, Path& out) {
  out.waypoints.clear();
  if (!valid_) return PathStatus::kNoField;
  const CellIndex start = free_space_.cell_of(from);
  if (!free_space_.is_free(start)) return PathStatus::kStartNotFree;
  std::int32_t cell = static_cast<std::int32_t>(padded(start));
  if (cost_[static_cast<std::size_t>(cell)] == kUnreached) return PathStatus::kUnreachable;

  const std::int32_t w = pw_;
  auto centre = [&](std::int32_t p) { return free_space_.centre_of({p % w - 1, p / w - 1}); };
  // Each step goes to a neighbour the field says lies on a shortest path (cost + move == own
  // cost), preferring the one nearest the source; costs fall strictly, so this ends at the source
  // after at most one step per free cell.
  std::size_t n = 0;
  raw_[n++] = from;
  while (cost_[static_cast<std::size_t>(cell)] != 0) {
    const std::uint32_t here = cost_[static_cast<std::size_t>(cell)];
    std::int32_t best = -1;
    std::uint32_t best_cost = kUnreached;
    const unsigned m = moves_[static_cast<std::size_t>(cell)];  // moves are symmetric
    for (unsigned k = 0; k < 8; ++k) {
      if (!(m & (1u << k))) continue;
      const std::int32_t nb = cell + offset_[k];
      const std::uint32_t c = cost_[static_cast<std::size_t>(nb)];
      if (c != kUnreached && c + (k < 4 ? kStraightCost : kDiagonalCost) == here && c < best_cost) {
        best = nb;
        best_cost = c;
      }
    }
    if (best < 0) return PathStatus::kUnreachable;  // cannot happen for a field computed here
    cell = best;
    if (cost_[static_cast<std::size_t>(cell)] != 0) raw_[n++] = centre(cell);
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
