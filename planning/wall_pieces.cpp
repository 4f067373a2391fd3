// Wall pieces: connected-component labelling of the occupied cells and the crossings of a
// segment (see wall_pieces.hpp).
#include "planning/wall_pieces.hpp"

#include <algorithm>
#include <utility>

#include "planning/grid_ray.hpp"

namespace commap::planning {

WallPieces::WallPieces(const OccupancyGrid& grid)
    : width_(grid.width()), height_(grid.height()), resolution_(grid.resolution()), origin_(grid.origin()) {
  label_.assign(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), -1);
  std::vector<CellIndex> stack;
  for (int row = 0; row < height_; ++row)
    for (int col = 0; col < width_; ++col) {
      const CellIndex start{col, row};
      if (grid.at(start) != Cell::kOccupied || label_[grid.index(start)] >= 0) continue;
      const std::int32_t id = pieces_++;
      label_[grid.index(start)] = id;
      stack.push_back(start);
      while (!stack.empty()) {
        const CellIndex c = stack.back();
        stack.pop_back();
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const CellIndex q{c.col + dc, c.row + dr};
            if (!grid.in_bounds(q) || grid.at(q) != Cell::kOccupied) continue;
            std::int32_t& l = label_[grid.index(q)];
            if (l >= 0) continue;
            l = id;
            stack.push_back(q);
          }
      }
    }
}

int WallPieces::piece_of(CellIndex c) const {
  if (c.col < 0 || c.row < 0 || c.col >= width_ || c.row >= height_) return -1;
  return label_[static_cast<std::size_t>(c.row) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(c.col)];
}

int WallPieces::crossed(Vec2 a, Vec2 b, std::span<std::uint16_t> out) const {
  // The walk of grid_segment_crossing (planning/grid_ray.hpp's walk_wall_runs); off the grid
  // reads as occupied (OccupancyGrid::at).
  const int cap = static_cast<int>(std::min<std::size_t>(out.size(), kMaxCrossed));
  int count = 0;
  const bool ok = walk_wall_runs(
                      origin_, resolution_, a, b,
                      [&](CellIndex c) {
                        const bool inside = c.col >= 0 && c.row >= 0 && c.col < width_ && c.row < height_;
                        return !inside || piece_of(c) >= 0;
                      },
                      [&](CellIndex c) {
                        if (count >= cap) return false;
                        const int id = piece_of(c);  // -1 off the grid
                        out[static_cast<std::size_t>(count++)] =
                            (id < 0 || id >= kOffMap) ? kOffMap : static_cast<std::uint16_t>(id);
                        return true;
                      })
                      .complete;
  // Stopped by the cap: the first `cap` crossings stand. Unusable points: nothing.
  if (!ok && count == 0) return 0;
  return count;
}

}  // namespace commap::planning
