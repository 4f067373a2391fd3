// Travel distances between any two places of the free space, in O(1): all pairs over a coarse
// grid of cells (1 m by default), computed once at start from the fine free space. PM's
// pruning (d_min in travel distance), its min-max assignment and the deadline's arrival
// estimates ask it thousands of times per plan, where a distance field per query (about 4 ms on
// the office map) would not fit the budget. Read-only after build(), so the simulator's robots
// share one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "common/result.hpp"
#include "common/vec2.hpp"
#include "planning/free_space.hpp"

namespace commap::planning {

class TravelTable {
 public:
  // Refuses (with a message) a cell size outside 0.2..5 m or a free space that needs more than
  // max_cells coarse cells (the table holds max_cells^2 / 2 distances of 2 bytes).
  static Result<std::unique_ptr<TravelTable>> build(const FreeSpace& free_space, double cell_m = 1.0,
                                                    std::size_t max_cells = 8192);

  // Metres along the free space from a to b (within about one coarse cell of the fine
  // distance field's answer); +infinity when either is not free or they are not connected.
  double distance(Vec2 a, Vec2 b) const;

  double cell_m() const { return cell_m_; }
  std::size_t cells() const { return cell_count_; }
  std::size_t bytes() const { return table_.size() * sizeof(std::uint16_t); }

 private:
  TravelTable() = default;
  const FreeSpace* free_space_ = nullptr;
  double cell_m_ = 1.0;
  int cols_ = 0, rows_ = 0;
  std::size_t cell_count_ = 0;
  std::vector<std::int32_t> coarse_of_;   // per coarse grid square: its cell number, or -1
  std::vector<std::uint16_t> table_;      // decimetres, 0xffff unreachable (packed upper triangle)
};

}  // namespace commap::planning
