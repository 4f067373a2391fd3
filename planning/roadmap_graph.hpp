// The roadmap graph G1 of the second seed (001, section II): nodes are places in the free space,
// edges drivable paths between neighbouring places with an integer cost in moves; and the
// radiomap graph R: the links (pairs of nodes) whose signal must be measured. G1 comes from a map
// (an approximate cell decomposition on a square grid, see roadmap_from_map) or from a text file
// (parse_roadmap). Planning-time code: it allocates, and is never called by a control loop.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "common/vec2.hpp"
#include "planning/free_space.hpp"

namespace commap::planning {

struct RoadmapEdge {
  int a = 0, b = 0;
  int cost = 1;          // moves: the seed counts one move per edge of G1
  double length_m = 0;   // metres, for reports (the drive itself is planned on the map)
};

// A pair of G1 nodes whose link is to be measured, a < b.
struct Link {
  int a = 0, b = 0;
  friend bool operator==(Link, Link) = default;
};

struct RoadmapGraph {
  std::vector<Vec2> nodes;
  std::vector<RoadmapEdge> edges;
  // Links given with the graph (a file's `link` lines); empty: R is derived (radiomap_within).
  std::vector<Link> links;
};

// Limits of what a roadmap may hold: the all-pairs table of kMaxRoadmapNodes nodes is 16 MB.
inline constexpr std::size_t kMaxRoadmapNodes = 2048;
inline constexpr std::size_t kMaxRoadmapEdges = 65536;
inline constexpr std::size_t kMaxRoadmapLinks = 65536;
inline constexpr int kMaxEdgeCost = 1000;
inline constexpr std::size_t kMaxRoadmapFileBytes = 4u << 20;

struct RoadmapOptions {
  double cell_m = 4.0;   // side of the squares of the decomposition
  int component = 0;     // the free-space component to cover (0: the largest)
};

// G1 from the free space: the map is cut into squares of cell_m; the free cells of one square that
// are connected inside it form one node (a wall through a square makes two, so no node straddles
// a wall), placed at its free cell nearest the cells' centroid. Two nodes are joined (cost 1, the
// straight length between them) when a robot can step from a fine cell of one into a fine cell of
// the other. The nodes cover exactly the chosen component, so G1 is connected. Error when the
// cell size is outside 0.5..50 m, the component is empty or there are more than
// kMaxRoadmapNodes nodes.
Result<RoadmapGraph> roadmap_from_map(const FreeSpace& free_space, const RoadmapOptions& options = {});

// The text format (planning/README.md, "Roadmap files"): '#' comments, blank lines, and
//   roadmap 1              first line that is not a comment: the format and its version
//   node ID X Y            ID = 0, 1, 2, ... in order; X, Y metres
//   edge A B [COST [LEN]]  an undirected drivable edge; COST moves (default 1), LEN metres
//   link A B               a link of R (optional; with none, R is derived from a range)
// Bounded: at most kMaxRoadmapFileBytes, 256 bytes a line, the kMax* counts; every error names
// `name`, the line and what is wrong. The graph must be connected (the seed's assumption).
Result<RoadmapGraph> parse_roadmap(std::string_view text, const std::string& name);
Result<RoadmapGraph> load_roadmap(const std::string& path);
std::string format_roadmap(const RoadmapGraph& graph);

// Every pair of nodes at most range_m apart (straight line): the seed's default R. Error when
// there would be more than max_links.
Result<std::vector<Link>> radiomap_within(const RoadmapGraph& graph, double range_m,
                                          std::size_t max_links = kMaxRoadmapLinks);

// All-pairs fewest moves over G1 (Dijkstra per node on the integer costs), row-major n x n;
// kUnreachable where no path exists.
inline constexpr std::int32_t kUnreachable = INT32_MAX / 4;
class MoveTable {
 public:
  explicit MoveTable(const RoadmapGraph& graph);
  std::size_t size() const { return n_; }
  std::int32_t operator()(int a, int b) const {
    return d_[static_cast<std::size_t>(a) * n_ + static_cast<std::size_t>(b)];
  }
  // The nodes of one fewest-moves path from a to b, a first and b last (empty if unreachable).
  std::vector<int> path(int a, int b) const;
  bool connected() const;

 private:
  std::size_t n_ = 0;
  std::vector<std::int32_t> d_;
  std::vector<std::vector<std::pair<int, int>>> adj_;  // (neighbour, cost)
};

// Whether the graph is sound (ids in range, no self edge, costs 1..kMaxEdgeCost, finite places,
// links between distinct nodes, connected): an Error says what is wrong.
Status check_roadmap(const RoadmapGraph& graph);

}  // namespace commap::planning
