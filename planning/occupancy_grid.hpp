// The occupancy grid every planner and the signal simulation work on: cells of a ROS map, each
// free, occupied or unknown, with the map's resolution and origin. Built once at start (it
// owns a heap buffer sized by the map); read-only and allocation-free afterwards.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "common/vec2.hpp"

namespace commap::planning {

enum class Cell : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

struct CellIndex {
  int col = 0;  // x, from the map's left edge
  int row = 0;  // y, from the map's bottom edge (map row 0 is the image's last row)
  friend constexpr bool operator==(CellIndex, CellIndex) = default;
};

// A floored grid coordinate as an int: values beyond +-2^30 cells (and NaN, which goes to the
// negative limit) saturate, so a point far off the map gives a cell outside it, never an overflow.
inline int grid_coordinate(double floored) {
  constexpr double kLimit = 1073741824.0;
  if (floored >= -kLimit && floored <= kLimit) return static_cast<int>(floored);
  return floored > 0 ? static_cast<int>(kLimit) : -static_cast<int>(kLimit);
}

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  // All cells start as `fill`.
  OccupancyGrid(int width, int height, double resolution, Vec2 origin, Cell fill = Cell::kUnknown)
      : width_(width), height_(height), resolution_(resolution), origin_(origin),
        cells_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill) {}

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }  // metres per cell
  Vec2 origin() const { return origin_; }             // map-frame position of cell (0,0)'s corner
  double width_m() const { return width_ * resolution_; }
  double height_m() const { return height_ * resolution_; }

  bool in_bounds(CellIndex c) const { return c.col >= 0 && c.row >= 0 && c.col < width_ && c.row < height_; }
  std::size_t index(CellIndex c) const {
    return static_cast<std::size_t>(c.row) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(c.col);
  }
  // Out-of-bounds cells read as occupied: nothing drives, or sees, past the map's edge.
  Cell at(CellIndex c) const { return in_bounds(c) ? cells_[index(c)] : Cell::kOccupied; }
  void set(CellIndex c, Cell v) { if (in_bounds(c)) cells_[index(c)] = v; }
  bool is_free(CellIndex c) const { return at(c) == Cell::kFree; }
  bool is_occupied(CellIndex c) const { return at(c) == Cell::kOccupied; }

  // The cell that contains a map-frame point (may be out of bounds).
  CellIndex cell_of(Vec2 p) const {
    return {grid_coordinate(std::floor((p.x - origin_.x) / resolution_)),
            grid_coordinate(std::floor((p.y - origin_.y) / resolution_))};
  }
  // The centre of a cell in the map frame.
  Vec2 centre_of(CellIndex c) const {
    return {origin_.x + (c.col + 0.5) * resolution_, origin_.y + (c.row + 0.5) * resolution_};
  }

  const std::vector<Cell>& cells() const { return cells_; }

 private:
  int width_ = 0;
  int height_ = 0;
  double resolution_ = 0.1;
  Vec2 origin_{};
  std::vector<Cell> cells_;
};

}  // namespace commap::planning
