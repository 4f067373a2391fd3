// Wall pieces of the map the robots are given: the 8-connected components of its occupied cells,
// and which pieces a straight segment crosses, walked as planning/wall_count.hpp walks it. The
// communication map learns one attenuation offset per piece from the readings
// (estimation/wall_offsets.hpp); estimation/ never sees this class (the tools adapt it).
// Built once (it allocates a label per cell); crossed() is const and allocation-free.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/vec2.hpp"
#include "planning/occupancy_grid.hpp"

namespace commap::planning {

class WallPieces {
 public:
  // Crossings a segment reports at most (the first along the symmetric walk).
  static constexpr int kMaxCrossed = 8;
  // Pieces above this label are reported as this value (kOffMap): a uint16 label per piece.
  static constexpr std::uint16_t kOffMap = 0xFFFF;

  WallPieces() = default;
  // Labels the occupied cells of `grid` in scan order (row by row from row 0, each row from
  // column 0), so labels depend only on the grid; keeps its frame.
  explicit WallPieces(const OccupancyGrid& grid);

  int piece_count() const { return pieces_; }
  // The piece of a cell, -1 if it is not occupied or outside the grid.
  int piece_of(CellIndex c) const;

  // The pieces the segment a-b crosses, one entry per run of occupied cells of non-zero length
  // (the runs grid_wall_count counts), in order along the walk from the lexicographically
  // smaller end, so (a, b) and (b, a) give the same list. A piece crossed twice (a U-shaped wall)
  // appears twice: each crossing attenuates. Runs outside the grid (which reads as occupied)
  // are kOffMap; pieces beyond 65534 are kOffMap too. Writes at most min(out.size(), kMaxCrossed)
  // entries and returns how many; 0 for unusable points (NaN, infinite).
  int crossed(Vec2 a, Vec2 b, std::span<std::uint16_t> out) const;

 private:
  int width_ = 0, height_ = 0;
  double resolution_ = 0.1;
  Vec2 origin_{};
  int pieces_ = 0;
  std::vector<std::int32_t> label_;  // per cell, -1 if not occupied
};

}  // namespace commap::planning
