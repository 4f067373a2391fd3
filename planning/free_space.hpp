// The free space A of the seed paper: the cells a TurtleBot 2 (footprint radius 0.18 m) can stand
// on. Occupied and unknown cells are inflated by the radius through an exact Euclidean distance
// transform, which also gives every cell's clearance in metres; the free space is split into
// connected components (a robot only reaches its own) and sampled uniformly over its area.
// Built once from a grid (allocates then); every query afterwards is allocation-free.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "common/rng.hpp"
#include "common/vec2.hpp"
#include "planning/occupancy_grid.hpp"

namespace commap::planning {

class FreeSpace {
 public:
  static constexpr double kTurtlebot2Radius = 0.18;  // metres

  explicit FreeSpace(const OccupancyGrid& grid, double robot_radius = kTurtlebot2Radius);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  Vec2 origin() const { return origin_; }
  double robot_radius() const { return robot_radius_; }
  bool in_bounds(CellIndex c) const { return c.col >= 0 && c.row >= 0 && c.col < width_ && c.row < height_; }
  std::size_t index(CellIndex c) const {
    return static_cast<std::size_t>(c.row) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(c.col);
  }
  CellIndex cell_of(Vec2 p) const;  // as OccupancyGrid::cell_of
  Vec2 centre_of(CellIndex c) const {
    return {origin_.x + (c.col + 0.5) * resolution_, origin_.y + (c.row + 0.5) * resolution_};
  }

  // In the free space: a free cell of the map whose clearance is at least the robot's radius.
  // Cells outside the map are never free.
  bool is_free(CellIndex c) const { return in_bounds(c) && component_[index(c)] >= 0; }
  bool is_free(Vec2 p) const { return is_free(cell_of(p)); }

  // A lower bound on the distance (metres) from the cell's centre to the nearest occupied or
  // unknown cell or the map's edge: the distance between the two cells' centres minus half a
  // cell's diagonal, so a robot of radius <= clearance standing at the centre touches no blocked
  // cell. 0 for blocked cells (and outside the map).
  double clearance(CellIndex c) const { return in_bounds(c) ? clearance_[index(c)] : 0.0; }

  // Connected components of the free space under the moves robots make on the grid (the 8
  // neighbours, a diagonal only when both cells beside it are free too, so no corner is cut).
  // Numbered 0..component_count()-1 by decreasing size; -1 for cells outside the free space.
  int component(CellIndex c) const { return in_bounds(c) ? component_[index(c)] : -1; }
  int component(Vec2 p) const { return component(cell_of(p)); }
  int component_count() const { return static_cast<int>(component_start_.size()) - 1; }
  std::size_t component_cells(int k) const {
    return k < 0 || k >= component_count() ? 0 : component_start_[static_cast<std::size_t>(k) + 1] - component_start_[static_cast<std::size_t>(k)];
  }
  std::size_t free_cells() const { return free_cells_.size(); }
  double free_area_m2() const { return static_cast<double>(free_cells_.size()) * resolution_ * resolution_; }

  // True when every cell the straight segment a-b passes through is in the free space (so a robot
  // centred anywhere on it keeps its clearance, up to the half-cell the segment may stray from a
  // cell's centre).
  bool line_of_sight(Vec2 a, Vec2 b) const;

  // A location drawn uniformly over the free area (a uniformly chosen free cell, then a uniform
  // point inside it), from the whole free space or only from `component` (>= 0). nullopt when
  // there is no free cell to draw from. Allocation-free; the caller owns and seeds the generator
  // (the same seed gives the same locations with the same standard library).
  template <class Rng>
  std::optional<Vec2> sample(Rng& rng, int component_id = -1) const {
    std::size_t begin = 0, end = free_cells_.size();
    if (component_id >= 0) {
      if (component_id >= component_count()) return std::nullopt;
      begin = component_start_[static_cast<std::size_t>(component_id)];
      end = component_start_[static_cast<std::size_t>(component_id) + 1];
    }
    if (begin == end) return std::nullopt;
    std::uniform_int_distribution<std::size_t> pick(begin, end - 1);
    std::uniform_real_distribution<double> inside(0.0, 1.0);
    const std::uint32_t i = free_cells_[pick(rng)];
    const CellIndex cell{static_cast<int>(i % static_cast<std::uint32_t>(width_)),
                         static_cast<int>(i / static_cast<std::uint32_t>(width_))};
    const Vec2 p{origin_.x + (cell.col + inside(rng)) * resolution_, origin_.y + (cell.row + inside(rng)) * resolution_};
    // Rounding can put a draw from the far end of [0, 1) on the next cell's edge (about once in
    // 2^50 draws); the cell's centre keeps the promise that the point is in the free space.
    return cell_of(p) == cell ? p : centre_of(cell);
  }

  // The same draw with the project's SplitMix64, whose numbers are specified bit for bit: the same
  // seed gives the same locations on every platform and standard library (the std distributions
  // of the template above are not specified across libraries). Prefer it wherever a run must
  // replay byte for byte (the simulator, the planners).
  std::optional<Vec2> sample(SplitMix64& rng, int component_id = -1) const;

 private:
  void compute_clearance(const OccupancyGrid& grid);
  void label_components();

  int width_ = 0;
  int height_ = 0;
  double resolution_ = 0.1;
  Vec2 origin_{};
  double robot_radius_ = kTurtlebot2Radius;
  std::vector<double> clearance_;           // metres, per cell
  std::vector<std::int32_t> component_;     // per cell, -1 outside the free space
  std::vector<std::uint32_t> free_cells_;   // free cell indices grouped by component
  std::vector<std::size_t> component_start_;  // component k's cells: [start[k], start[k+1])
};

}  // namespace commap::planning
