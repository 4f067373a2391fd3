// G1 from a map or a file, R from a range, and the all-pairs fewest moves (roadmap_graph.hpp).
#include "planning/roadmap_graph.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <queue>
#include <tuple>
#include <utility>

#include "common/file_io.hpp"

namespace commap::planning {

namespace {

Error fail(const std::string& what) { return Error{what}; }

}  // namespace

Result<RoadmapGraph> roadmap_from_map(const FreeSpace& fs, const RoadmapOptions& o) {
  if (!std::isfinite(o.cell_m) || o.cell_m < 0.5 || o.cell_m > 50.0)
    return fail("roadmap: cell size must be in 0.5..50 m, got " + std::to_string(o.cell_m));
  if (o.component < 0 || o.component >= fs.component_count() || fs.component_cells(o.component) == 0)
    return fail("roadmap: the free space has no component " + std::to_string(o.component));
  const int side = std::max(1, static_cast<int>(std::lround(o.cell_m / fs.resolution())));
  const int w = fs.width(), h = fs.height();
  std::vector<int> label(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), -1);
  auto in_target = [&](CellIndex c) { return fs.component(c) == o.component; };
  // A robot's step between fine cells: the 8 neighbours, a diagonal only when both cells beside
  // it are free (FreeSpace's rule), so the nodes' adjacency is the robot's.
  auto step_ok = [&](CellIndex c, int dx, int dy) {
    const CellIndex n{c.col + dx, c.row + dy};
    if (!in_target(n)) return false;
    if (dx != 0 && dy != 0) return fs.is_free(CellIndex{c.col + dx, c.row}) && fs.is_free(CellIndex{c.col, c.row + dy});
    return true;
  };
  RoadmapGraph g;
  std::vector<CellIndex> queue, members;
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const CellIndex seed{col, row};
      if (!in_target(seed) || label[fs.index(seed)] >= 0) continue;
      if (g.nodes.size() >= kMaxRoadmapNodes) {
        char cell[32];  // as the option was given (0.5, not std::to_string's 0.500000)
        std::snprintf(cell, sizeof cell, "%g", o.cell_m);
        return fail("roadmap: more than " + std::to_string(kMaxRoadmapNodes) + " nodes at a cell size of " + cell +
                    " m; use larger cells");
      }
      const int id = static_cast<int>(g.nodes.size());
      const int sx = col / side, sy = row / side;
      queue.assign(1, seed);
      members.clear();
      label[fs.index(seed)] = id;
      double cx = 0, cy = 0;
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const CellIndex c = queue[q];
        members.push_back(c);
        cx += c.col;
        cy += c.row;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if ((dx == 0 && dy == 0) || !step_ok(c, dx, dy)) continue;
            const CellIndex n{c.col + dx, c.row + dy};
            if (n.col / side != sx || n.row / side != sy || label[fs.index(n)] >= 0) continue;
            label[fs.index(n)] = id;
            queue.push_back(n);
          }
      }
      cx /= static_cast<double>(members.size());
      cy /= static_cast<double>(members.size());
      // The member nearest the centroid; among equals the one with the most clearance.
      CellIndex best = members[0];
      double best_d = INFINITY;
      for (const CellIndex c : members) {
        const double d = std::hypot(c.col - cx, c.row - cy) - 1e-3 * fs.clearance(c);
        if (d < best_d) best_d = d, best = c;
      }
      g.nodes.push_back(fs.centre_of(best));
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const CellIndex c{col, row};
      const int u = label[fs.index(c)];
      if (u < 0) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx == 0 && dy == 0) || !step_ok(c, dx, dy)) continue;
          const int v = label[fs.index(CellIndex{col + dx, row + dy})];
          if (v > u) pairs.emplace_back(u, v);
        }
    }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  if (pairs.size() > kMaxRoadmapEdges) return fail("roadmap: more than " + std::to_string(kMaxRoadmapEdges) + " edges");
  for (const auto& [a, b] : pairs)
    g.edges.push_back({a, b, 1, distance(g.nodes[static_cast<std::size_t>(a)], g.nodes[static_cast<std::size_t>(b)])});
  return g;
}

// ---- the text format -------------------------------------------------------------------------

namespace {

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> w;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t s = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > s) w.push_back(line.substr(s, i - s));
  }
  return w;
}

bool parse_int(std::string_view s, long lo, long hi, long* out) {
  if (s.empty() || s.size() > 12 || s.find_first_not_of("0123456789") != std::string_view::npos) return false;
  const std::string t(s);
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(t.c_str(), &end, 10);
  if (errno != 0 || end != t.c_str() + t.size() || v < lo || v > hi) return false;
  *out = v;
  return true;
}

bool parse_real(std::string_view s, double* out) {
  if (s.empty() || s.size() > 32 || s.find_first_not_of("0123456789+-.eE") != std::string_view::npos) return false;
  const std::string t(s);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (errno == ERANGE || end != t.c_str() + t.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

Status check_roadmap(const RoadmapGraph& g) {
  const long n = static_cast<long>(g.nodes.size());
  if (n == 0) return Error{"the roadmap has no nodes"};
  if (g.nodes.size() > kMaxRoadmapNodes) return Error{"more than " + std::to_string(kMaxRoadmapNodes) + " nodes"};
  for (std::size_t i = 0; i < g.nodes.size(); ++i)
    if (!std::isfinite(g.nodes[i].x) || !std::isfinite(g.nodes[i].y) || std::abs(g.nodes[i].x) > 1e5 ||
        std::abs(g.nodes[i].y) > 1e5)
      return Error{"node " + std::to_string(i) + ": its place is not finite within +-1e5 m"};
  for (const RoadmapEdge& e : g.edges) {
    if (e.a < 0 || e.b < 0 || e.a >= n || e.b >= n)
      return Error{"edge " + std::to_string(e.a) + " " + std::to_string(e.b) + ": no such node (0.." + std::to_string(n - 1) + ")"};
    if (e.a == e.b) return Error{"edge " + std::to_string(e.a) + " " + std::to_string(e.b) + ": joins a node to itself"};
    if (e.cost < 1 || e.cost > kMaxEdgeCost)
      return Error{"edge " + std::to_string(e.a) + " " + std::to_string(e.b) + ": cost must be 1.." + std::to_string(kMaxEdgeCost)};
    if (!std::isfinite(e.length_m) || e.length_m < 0) return Error{"edge " + std::to_string(e.a) + " " + std::to_string(e.b) + ": length must be finite and >= 0"};
  }
  for (const Link& l : g.links) {
    if (l.a < 0 || l.b < 0 || l.a >= n || l.b >= n)
      return Error{"link " + std::to_string(l.a) + " " + std::to_string(l.b) + ": no such node (0.." + std::to_string(n - 1) + ")"};
    if (l.a == l.b) return Error{"link " + std::to_string(l.a) + " " + std::to_string(l.b) + ": a link needs two nodes"};
  }
  if (!MoveTable(g).connected()) return Error{"the roadmap is not connected (the seed's G1 is)"};
  return Done{};
}

Result<RoadmapGraph> parse_roadmap(std::string_view text, const std::string& name) {
  if (text.size() > kMaxRoadmapFileBytes)
    return fail(name + ": larger than " + std::to_string(kMaxRoadmapFileBytes) + " bytes");
  RoadmapGraph g;
  bool header = false;
  std::size_t pos = 0, line_no = 0;
  // Each edge and link with its line, so that one given twice is reported where it is.
  std::vector<std::tuple<int, int, std::size_t>> seen_edges, seen_links;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const std::string at = name + ":" + std::to_string(line_no) + ": ";
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.size() > 256) return fail(at + "line longer than 256 bytes");
    for (const char ch : line)
      if (ch != '\t' && (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) > 0x7e))
        return fail(at + "byte " + std::to_string(static_cast<unsigned char>(ch)) + " is not printable ASCII");
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const auto w = split_words(line);
    if (w.empty()) continue;
    if (!header) {
      if (w.size() != 2 || w[0] != "roadmap") return fail(at + "expected the header 'roadmap 1'");
      if (w[1] != "1") return fail(at + "unsupported roadmap version '" + std::string(w[1]) + "' (this reads 1)");
      header = true;
      continue;
    }
    const long n = static_cast<long>(g.nodes.size());
    if (w[0] == "node") {
      if (w.size() != 4) return fail(at + "node: expected 'node ID X Y'");
      long id = 0;
      if (!parse_int(w[1], 0, static_cast<long>(kMaxRoadmapNodes), &id)) return fail(at + "node: ID '" + std::string(w[1]) + "' is not a whole number");
      if (id != n) return fail(at + "node: IDs go 0, 1, 2, ... in order; expected " + std::to_string(n) + ", got " + std::to_string(id));
      if (g.nodes.size() >= kMaxRoadmapNodes) return fail(at + "more than " + std::to_string(kMaxRoadmapNodes) + " nodes");
      Vec2 p{};
      if (!parse_real(w[2], &p.x) || !parse_real(w[3], &p.y) || std::abs(p.x) > 1e5 || std::abs(p.y) > 1e5)
        return fail(at + "node " + std::to_string(id) + ": X and Y must be finite numbers within +-1e5 m");
      g.nodes.push_back(p);
    } else if (w[0] == "edge" || w[0] == "link") {
      const bool edge = w[0] == "edge";
      const std::string what(w[0]);
      if (edge ? (w.size() < 3 || w.size() > 5) : w.size() != 3)
        return fail(at + (edge ? "edge: expected 'edge A B [COST [LENGTH]]'" : "link: expected 'link A B'"));
      long a = 0, b = 0;
      if (!parse_int(w[1], 0, n - 1, &a) || !parse_int(w[2], 0, n - 1, &b))
        return fail(at + what + ": " + std::string(w[1]) + " " + std::string(w[2]) + ": not nodes defined above (0.." +
                    std::to_string(n - 1) + ")");
      if (a == b) return fail(at + what + ": joins node " + std::to_string(a) + " to itself");
      const std::pair<int, int> key{static_cast<int>(std::min(a, b)), static_cast<int>(std::max(a, b))};
      auto& seen = edge ? seen_edges : seen_links;
      seen.emplace_back(key.first, key.second, line_no);
      if (edge) {
        if (g.edges.size() >= kMaxRoadmapEdges) return fail(at + "more than " + std::to_string(kMaxRoadmapEdges) + " edges");
        long cost = 1;
        double len = distance(g.nodes[static_cast<std::size_t>(a)], g.nodes[static_cast<std::size_t>(b)]);
        if (w.size() >= 4 && !parse_int(w[3], 1, kMaxEdgeCost, &cost))
          return fail(at + "edge: COST '" + std::string(w[3]) + "' must be a whole number of moves 1.." + std::to_string(kMaxEdgeCost));
        if (w.size() == 5 && (!parse_real(w[4], &len) || len < 0 || len > 1e6))
          return fail(at + "edge: LENGTH '" + std::string(w[4]) + "' must be metres in 0..1e6");
        g.edges.push_back({static_cast<int>(a), static_cast<int>(b), static_cast<int>(cost), len});
      } else {
        if (g.links.size() >= kMaxRoadmapLinks) return fail(at + "more than " + std::to_string(kMaxRoadmapLinks) + " links");
        g.links.push_back({key.first, key.second});
      }
    } else {
      return fail(at + "unknown line '" + std::string(w[0]) + "' (expected node, edge or link)");
    }
  }
  if (!header) return fail(name + ": empty: no 'roadmap 1' header");
  if (g.nodes.empty()) return fail(name + ": no nodes");
  for (auto* seen : {&seen_edges, &seen_links}) {
    std::sort(seen->begin(), seen->end());  // by the pair, then by line: the first of a pair comes first
    const auto same_pair = [](const auto& x, const auto& y) {
      return std::get<0>(x) == std::get<0>(y) && std::get<1>(x) == std::get<1>(y);
    };
    if (const auto d = std::adjacent_find(seen->begin(), seen->end(), same_pair); d != seen->end())
      return fail(name + ":" + std::to_string(std::get<2>(*std::next(d))) + ": " + (seen == &seen_edges ? "edge " : "link ") +
                  std::to_string(std::get<0>(*d)) + " " + std::to_string(std::get<1>(*d)) + " is given twice (first on line " +
                  std::to_string(std::get<2>(*d)) + ")");
  }
  if (Status s = check_roadmap(g); !s) return fail(name + ": " + s.error().message);
  return g;
}

Result<RoadmapGraph> load_roadmap(const std::string& path) {
  auto bytes = read_file(path, kMaxRoadmapFileBytes);
  if (!bytes.ok()) return bytes.error();
  const auto& b = bytes.value();
  return parse_roadmap(std::string_view(reinterpret_cast<const char*>(b.data()), b.size()), path);
}

std::string format_roadmap(const RoadmapGraph& g) {
  std::string out = "# commap roadmap graph G1 (planning/README.md, \"Roadmap files\")\nroadmap 1\n";
  char buf[128];
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    std::snprintf(buf, sizeof buf, "node %zu %.3f %.3f\n", i, g.nodes[i].x, g.nodes[i].y);
    out += buf;
  }
  for (const RoadmapEdge& e : g.edges) {
    std::snprintf(buf, sizeof buf, "edge %d %d %d %.3f\n", e.a, e.b, e.cost, e.length_m);
    out += buf;
  }
  for (const Link& l : g.links) {
    std::snprintf(buf, sizeof buf, "link %d %d\n", l.a, l.b);
    out += buf;
  }
  return out;
}

Result<std::vector<Link>> radiomap_within(const RoadmapGraph& g, double range_m, std::size_t max_links) {
  if (!std::isfinite(range_m) || range_m <= 0) return fail("radiomap: the range must be a positive number of metres");
  std::vector<Link> links;
  for (std::size_t a = 0; a < g.nodes.size(); ++a)
    for (std::size_t b = a + 1; b < g.nodes.size(); ++b)
      if (distance(g.nodes[a], g.nodes[b]) <= range_m) {
        if (links.size() >= max_links)
          return fail("radiomap: more than " + std::to_string(max_links) + " links within " + std::to_string(range_m) +
                      " m; use a shorter range or larger cells");
        links.push_back({static_cast<int>(a), static_cast<int>(b)});
      }
  return links;
}

// ---- fewest moves ----------------------------------------------------------------------------

MoveTable::MoveTable(const RoadmapGraph& g) : n_(g.nodes.size()), d_(n_ * n_, kUnreachable), adj_(n_) {
  for (const RoadmapEdge& e : g.edges) {
    if (e.a < 0 || e.b < 0 || static_cast<std::size_t>(e.a) >= n_ || static_cast<std::size_t>(e.b) >= n_) continue;
    adj_[static_cast<std::size_t>(e.a)].emplace_back(e.b, e.cost);
    adj_[static_cast<std::size_t>(e.b)].emplace_back(e.a, e.cost);
  }
  using Item = std::pair<std::int32_t, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
  for (std::size_t s = 0; s < n_; ++s) {
    std::int32_t* row = &d_[s * n_];
    row[s] = 0;
    pq.emplace(0, static_cast<int>(s));
    while (!pq.empty()) {
      const auto [du, u] = pq.top();
      pq.pop();
      if (du > row[u]) continue;
      for (const auto& [v, c] : adj_[static_cast<std::size_t>(u)])
        if (du + c < row[v]) {
          row[v] = du + c;
          pq.emplace(row[v], v);
        }
    }
  }
}

bool MoveTable::connected() const {
  for (std::size_t i = 0; i < n_; ++i)
    if (d_[i] >= kUnreachable) return false;
  return true;
}

std::vector<int> MoveTable::path(int a, int b) const {
  std::vector<int> p;
  if ((*this)(a, b) >= kUnreachable) return p;
  p.push_back(a);
  int u = a;
  while (u != b) {
    // A neighbour one edge closer to b on a shortest path (lowest id among equals: deterministic).
    int next = -1;
    for (const auto& [v, c] : adj_[static_cast<std::size_t>(u)])
      if (c + (*this)(v, b) == (*this)(u, b) && (next < 0 || v < next)) next = v;
    if (next < 0) break;
    p.push_back(next);
    u = next;
  }
  return p;
}

}  // namespace commap::planning
