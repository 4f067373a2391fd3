// Travel distances between any two places of the free space, in O(1): all pairs over a coarse
// grid of cells (1 m by default), computed once at start from the fine free space. PM's
// pruning (d_min in travel distance), its min-max assignment and the deadline's arrival
// estimates ask it thousands of times per plan, where a distance field per query (about 4 ms on
// the office map) would not fit the budget. Read-only after build(), so the simulator's robots
// share one.
//
// How (planning/README.md, "PM planner and travel table", has the measured accuracy):
// - nodes: the free fine cells of one coarse square that are connected to each other inside the
//   square (a wall through a square makes two nodes, so a place is never tied to the other side
//   of the wall); each node's representative is the centre of its fine cell nearest the node's
//   centroid;
// - edges: between the representatives of nodes in squares up to kReach squares apart when the
//   straight move between them is in the fine free space (line of sight on the inflated grid),
//   costing its length; and between nodes whose fine cells touch, when they have no such line,
//   costing the shortest 8-connected fine path inside the two nodes. Every edge is a path a
//   robot can drive, so table distances are upper bounds on representative-to-representative
//   travel, and the graph's components are exactly FreeSpace's;
// - one Dijkstra per node over that graph; decimetres (rounded), packed upper triangle;
// - distance(a, b): with t the table's distance between a's and b's nodes and legs the straight
//   distances from a and from b to their representatives, the middle of the triangle
//   inequality's bounds, (max(|a - b|, t - legs) + t + legs) / 2; |a - b| when both are in the
//   same node. Never below |a - b|; in an open room within the legs of it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "common/result.hpp"
#include "common/vec2.hpp"
#include "planning/free_space.hpp"

namespace commap::planning {

class TravelTable {
 public:
  // Squares apart (in each axis) that a line-of-sight edge may join: 2 gives the 24 neighbours
  // (directions every 26.6 degrees or finer, as the fine distance field's 16-connectivity).
  static constexpr int kReach = 3;
  static constexpr std::uint16_t kUnreachable = 0xffff;

  // Refuses (with a message) a cell size outside 0.2..5 m or a free space that needs more than
  // max_cells coarse cells (the table holds max_cells^2 / 2 distances of 2 bytes). The square is
  // a whole number of fine cells: cell_m() is cell_m rounded to the map's resolution (at least one
  // fine cell). Keeps a pointer to free_space, which must outlive the table.
  static Result<std::unique_ptr<TravelTable>> build(const FreeSpace& free_space, double cell_m = 1.0,
                                                    std::size_t max_cells = 8192);

  // Metres along the free space from a to b (within about one coarse cell of the fine
  // distance field's answer); +infinity when either is not free or they are not connected.
  double distance(Vec2 a, Vec2 b) const { return distance(locate(a), locate(b)); }

  // A place resolved to its node once, for callers that ask about the same place many times
  // (the planner's joint waypoints): distance(locate(a), locate(b)) == distance(a, b).
  struct Place {
    Vec2 p;
    std::int32_t node = -1;  // -1: not in the free space
    double leg = 0.0;        // metres from p to its node's representative
  };
  Place locate(Vec2 p) const;
  double distance(const Place& a, const Place& b) const {
    if (a.node < 0 || b.node < 0) return std::numeric_limits<double>::infinity();
    const double e = straight(a.p, b.p);
    if (a.node == b.node) return e;
    const std::uint16_t d = table_[packed(a.node, b.node)];
    if (d == kUnreachable) return std::numeric_limits<double>::infinity();
    // The middle of the two bounds the triangle inequality puts on the travel from a to b given
    // the representatives' distance t: at most t + legs, at least max(|a - b|, t - legs). The
    // upper bound alone overestimates by the legs on average (about 0.8 m at 1 m squares).
    const double t = d * 0.1, legs = a.leg + b.leg;  // grouped so that (a, b) and (b, a) agree bit for bit
    return 0.5 * (std::max(e, t - legs) + (t + legs));
  }

  double cell_m() const { return cell_m_; }
  std::size_t cells() const { return cell_count_; }  // nodes (coarse cells with free space)
  std::size_t bytes() const { return table_.size() * sizeof(std::uint16_t); }  // the distance table
  // Everything the table keeps: distances, the per-fine-cell node map, the representatives.
  std::size_t total_bytes() const {
    return bytes() + node_of_.size() * sizeof(std::int32_t) + rep_.size() * sizeof(Vec2);
  }
  Vec2 representative(std::size_t node) const { return rep_[node]; }

  // sqrt(dx^2 + dy^2): IEEE-exact, so the same on every platform (std::hypot is not).
  static double straight(Vec2 a, Vec2 b) {
    const double dx = a.x - b.x, dy = a.y - b.y;
    return std::sqrt(dx * dx + dy * dy);
  }

 private:
  TravelTable() = default;
  std::size_t packed(std::int32_t a, std::int32_t b) const {
    std::size_t i = static_cast<std::size_t>(a), j = static_cast<std::size_t>(b);
    if (i > j) std::swap(i, j);
    // Row i of the upper triangle (diagonal included) starts after i rows of n, n-1, ... entries.
    return i * cell_count_ - i * (i - 1) / 2 + (j - i);
  }

  const FreeSpace* free_space_ = nullptr;
  double cell_m_ = 1.0;
  int cols_ = 0, rows_ = 0;  // coarse squares
  std::size_t cell_count_ = 0;
  std::vector<std::int32_t> node_of_;     // per fine cell: its node, or -1 outside the free space
  std::vector<Vec2> rep_;                 // per node: its representative
  std::vector<std::uint16_t> table_;      // decimetres, kUnreachable (packed upper triangle)
};

}  // namespace commap::planning
