// TravelTable construction: nodes (connected free pieces of coarse squares), the coarse graph of
// drivable edges between their representatives, and one Dijkstra per node into the packed table.
#include "planning/travel_table.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <string>
#include <utility>

namespace commap::planning {
namespace {

struct Edge {
  std::int32_t u, v;
  double w;
};

// The robots' moves on the fine grid (planning/free_space.hpp): 8 neighbours, a diagonal only
// when both cells beside it are free.
bool move_allowed(const FreeSpace& fs, CellIndex c, int dc, int dr) {
  const CellIndex n{c.col + dc, c.row + dr};
  if (!fs.is_free(n)) return false;
  if (dc != 0 && dr != 0) return fs.is_free(CellIndex{c.col + dc, c.row}) && fs.is_free(CellIndex{c.col, c.row + dr});
  return true;
}

}  // namespace

TravelTable::Place TravelTable::locate(Vec2 p) const {
  Place out;
  out.p = p;
  const CellIndex c = free_space_->cell_of(p);
  if (!free_space_->is_free(c)) return out;
  out.node = node_of_[free_space_->index(c)];
  out.leg = straight(p, rep_[static_cast<std::size_t>(out.node)]);
  return out;
}

Result<std::unique_ptr<TravelTable>> TravelTable::build(const FreeSpace& fs, double cell_m, std::size_t max_cells) {
  if (!std::isfinite(cell_m) || cell_m < 0.2 || cell_m > 5.0) {
    return Error{"TravelTable: cell size must be within 0.2..5 m, got " + std::to_string(cell_m)};
  }
  std::unique_ptr<TravelTable> t(new TravelTable());
  t->free_space_ = &fs;
  const double res = fs.resolution();
  const int k = std::max(1, static_cast<int>(std::lround(cell_m / res)));  // fine cells per square side
  t->cell_m_ = k * res;
  const int W = fs.width(), H = fs.height();
  t->cols_ = (W + k - 1) / k;
  t->rows_ = (H + k - 1) / k;
  const std::size_t fine = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  t->node_of_.assign(fine, -1);

  // Nodes, square by square (row-major), so the nodes of a square are consecutive numbers.
  const std::size_t squares = static_cast<std::size_t>(t->cols_) * static_cast<std::size_t>(t->rows_);
  std::vector<std::int32_t> square_start(squares + 1, 0);
  std::vector<std::int32_t> node_square;
  std::vector<CellIndex> piece;
  for (int sr = 0; sr < t->rows_; ++sr) {
    for (int sc = 0; sc < t->cols_; ++sc) {
      const std::size_t sq = static_cast<std::size_t>(sr) * static_cast<std::size_t>(t->cols_) + static_cast<std::size_t>(sc);
      square_start[sq] = static_cast<std::int32_t>(t->rep_.size());
      const int c0 = sc * k, r0 = sr * k, c1 = std::min(W, c0 + k), r1 = std::min(H, r0 + k);
      auto inside = [&](CellIndex c) { return c.col >= c0 && c.col < c1 && c.row >= r0 && c.row < r1; };
      for (int r = r0; r < r1; ++r) {
        for (int c = c0; c < c1; ++c) {
          const CellIndex start{c, r};
          if (!fs.is_free(start) || t->node_of_[fs.index(start)] >= 0) continue;
          if (t->rep_.size() >= max_cells) {
            return Error{"TravelTable: the free space needs more than max_cells = " + std::to_string(max_cells) +
                         " coarse cells of " + std::to_string(t->cell_m_) + " m (use larger cells)"};
          }
          const auto id = static_cast<std::int32_t>(t->rep_.size());
          piece.clear();
          piece.push_back(start);
          t->node_of_[fs.index(start)] = id;
          double sx = 0.0, sy = 0.0;
          for (std::size_t head = 0; head < piece.size(); ++head) {
            const CellIndex cur = piece[head];
            sx += cur.col;
            sy += cur.row;
            for (int dr = -1; dr <= 1; ++dr) {
              for (int dc = -1; dc <= 1; ++dc) {
                const CellIndex n{cur.col + dc, cur.row + dr};
                if ((dc == 0 && dr == 0) || !inside(n) || !move_allowed(fs, cur, dc, dr)) continue;
                if (t->node_of_[fs.index(n)] >= 0) continue;
                t->node_of_[fs.index(n)] = id;
                piece.push_back(n);
              }
            }
          }
          // The representative: the piece's cell nearest its centroid (first in BFS order on ties).
          const double cx = sx / static_cast<double>(piece.size()), cy = sy / static_cast<double>(piece.size());
          CellIndex best = piece[0];
          double best_d2 = 1e300;
          for (const CellIndex cur : piece) {
            const double d2 = (cur.col - cx) * (cur.col - cx) + (cur.row - cy) * (cur.row - cy);
            if (d2 < best_d2) {
              best_d2 = d2;
              best = cur;
            }
          }
          t->rep_.push_back(fs.centre_of(best));
          node_square.push_back(static_cast<std::int32_t>(sq));
        }
      }
    }
  }
  square_start[squares] = static_cast<std::int32_t>(t->rep_.size());
  const std::size_t n = t->rep_.size();
  t->cell_count_ = n;

  // Edges. Line of sight between representatives up to kReach squares apart.
  std::vector<Edge> edges;
  for (std::size_t u = 0; u < n; ++u) {
    const int sq = node_square[u];
    const int sc = sq % t->cols_, sr = sq / t->cols_;
    const int comp = fs.component(t->rep_[u]);
    for (int dr = -kReach; dr <= kReach; ++dr) {
      for (int dc = -kReach; dc <= kReach; ++dc) {
        const int oc = sc + dc, orow = sr + dr;
        if (oc < 0 || orow < 0 || oc >= t->cols_ || orow >= t->rows_) continue;
        const std::size_t osq = static_cast<std::size_t>(orow) * static_cast<std::size_t>(t->cols_) + static_cast<std::size_t>(oc);
        for (std::int32_t v = square_start[osq]; v < square_start[osq + 1]; ++v) {
          if (static_cast<std::size_t>(v) <= u || fs.component(t->rep_[static_cast<std::size_t>(v)]) != comp) continue;
          const Vec2 a = t->rep_[u], b = t->rep_[static_cast<std::size_t>(v)];
          if (fs.line_of_sight(a, b)) edges.push_back({static_cast<std::int32_t>(u), v, straight(a, b)});
        }
      }
    }
  }
  // Nodes whose fine cells touch but whose representatives do not see each other: the shortest
  // fine path inside the two nodes (they are connected through the touching cells).
  std::vector<std::pair<std::int32_t, std::int32_t>> touching;
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      const CellIndex cur{c, r};
      const std::int32_t a = t->node_of_[fs.index(cur)];
      if (a < 0) continue;
      for (int dr = 0; dr <= 1; ++dr) {  // each neighbouring pair once: the forward half of the moves
        for (int dc = -1; dc <= 1; ++dc) {
          if (dr == 0 && dc <= 0) continue;
          if (!move_allowed(fs, cur, dc, dr)) continue;
          const std::int32_t b = t->node_of_[fs.index(CellIndex{c + dc, r + dr})];
          if (b != a) touching.emplace_back(std::min(a, b), std::max(a, b));
        }
      }
    }
  }
  std::sort(touching.begin(), touching.end());
  touching.erase(std::unique(touching.begin(), touching.end()), touching.end());
  std::vector<double> fine_dist(fine, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> touched;
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> fine_queue;
  for (const auto& [a, b] : touching) {
    const Vec2 ra = t->rep_[static_cast<std::size_t>(a)], rb = t->rep_[static_cast<std::size_t>(b)];
    if (fs.line_of_sight(ra, rb)) continue;  // already a line-of-sight edge (adjacent squares)
    const CellIndex from = fs.cell_of(ra), to = fs.cell_of(rb);
    const std::size_t goal = fs.index(to);
    fine_dist[fs.index(from)] = 0.0;
    touched.push_back(fs.index(from));
    fine_queue.emplace(0.0, fs.index(from));
    double found = std::numeric_limits<double>::infinity();
    while (!fine_queue.empty()) {
      const auto [d, i] = fine_queue.top();
      fine_queue.pop();
      if (d > fine_dist[i]) continue;
      if (i == goal) {
        found = d;
        break;
      }
      const CellIndex cur{static_cast<int>(i % static_cast<std::size_t>(W)), static_cast<int>(i / static_cast<std::size_t>(W))};
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          if ((dc == 0 && dr == 0) || !move_allowed(fs, cur, dc, dr)) continue;
          const std::size_t ni = fs.index(CellIndex{cur.col + dc, cur.row + dr});
          if (t->node_of_[ni] != a && t->node_of_[ni] != b) continue;
          const double nd = d + (dc != 0 && dr != 0 ? std::sqrt(2.0) : 1.0) * res;
          if (nd < fine_dist[ni]) {
            if (fine_dist[ni] == std::numeric_limits<double>::infinity()) touched.push_back(ni);
            fine_dist[ni] = nd;
            fine_queue.emplace(nd, ni);
          }
        }
      }
    }
    while (!fine_queue.empty()) fine_queue.pop();
    for (const std::size_t i : touched) fine_dist[i] = std::numeric_limits<double>::infinity();
    touched.clear();
    if (std::isfinite(found)) edges.push_back({a, b, found});
  }

  // Adjacency (CSR) with integer centimetre weights, and one Dijkstra per node with Dial's bucket
  // queue (a ring of max weight + 1 buckets, lazy deletion): O(edges + distance range) per node,
  // about 6x faster here than a binary heap. Rounding each edge to the centimetre costs at most
  // half a centimetre per edge of a path.
  std::vector<std::size_t> first(n + 1, 0);
  for (const Edge& e : edges) {
    ++first[static_cast<std::size_t>(e.u) + 1];
    ++first[static_cast<std::size_t>(e.v) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) first[i + 1] += first[i];
  std::vector<std::int32_t> adj_node(first[n]);
  std::vector<std::uint32_t> adj_cm(first[n]);
  std::uint32_t max_cm = 1;
  {
    std::vector<std::size_t> fill(first.begin(), first.end() - 1);
    for (const Edge& e : edges) {
      const auto cm = static_cast<std::uint32_t>(std::max(1.0, std::round(e.w * 100.0)));
      max_cm = std::max(max_cm, cm);
      adj_node[fill[static_cast<std::size_t>(e.u)]] = e.v;
      adj_cm[fill[static_cast<std::size_t>(e.u)]++] = cm;
      adj_node[fill[static_cast<std::size_t>(e.v)]] = e.u;
      adj_cm[fill[static_cast<std::size_t>(e.v)]++] = cm;
    }
  }
  t->table_.assign(n * (n + 1) / 2, kUnreachable);
  constexpr std::uint32_t kFar = std::numeric_limits<std::uint32_t>::max();
  constexpr std::uint32_t kMaxCm = 655340;  // 6553.4 m: the largest distance a table entry holds
  std::vector<std::uint32_t> dist(n, kFar);
  const std::size_t ring = static_cast<std::size_t>(max_cm) + 1;  // keys in [cur, cur + max_cm]: distinct buckets
  std::vector<std::int32_t> head(ring, -1);
  struct Entry {
    std::int32_t node, next;
  };
  std::vector<Entry> pool(first[n] + 1);  // at most one entry per relaxation, plus the source
  std::vector<std::int32_t> reached;
  reached.reserve(n);
  for (std::size_t s = 0; s < n; ++s) {
    std::int32_t free_entry = 0;  // the pool is used from the start for each source
    std::int32_t spare = -1;      // popped entries, reused
    auto push = [&](std::int32_t node, std::uint32_t key) {
      std::int32_t e;
      if (spare >= 0) {
        e = spare;
        spare = pool[static_cast<std::size_t>(e)].next;
      } else {
        e = free_entry++;
      }
      const std::size_t b = key % ring;
      pool[static_cast<std::size_t>(e)] = {node, head[b]};
      head[b] = e;
    };
    reached.clear();
    dist[s] = 0;
    push(static_cast<std::int32_t>(s), 0);
    std::size_t pending = 1;
    for (std::uint32_t cur = 0; pending > 0; ++cur) {
      const std::size_t b = cur % ring;
      while (head[b] >= 0) {
        const std::int32_t e = head[b];
        head[b] = pool[static_cast<std::size_t>(e)].next;
        const auto u = static_cast<std::size_t>(pool[static_cast<std::size_t>(e)].node);
        pool[static_cast<std::size_t>(e)].next = spare;
        spare = e;
        --pending;
        if (dist[u] != cur) continue;  // stale: settled earlier with a smaller distance
        reached.push_back(static_cast<std::int32_t>(u));
        for (std::size_t j = first[u]; j < first[u + 1]; ++j) {
          const auto v = static_cast<std::size_t>(adj_node[j]);
          const std::uint32_t nd = cur + adj_cm[j];
          if (nd < dist[v]) {
            dist[v] = nd;
            push(adj_node[j], nd);
            ++pending;
          }
        }
      }
    }
    for (const std::int32_t v : reached) {
      const auto vv = static_cast<std::size_t>(v);
      if (vv >= s) {
        if (dist[vv] > kMaxCm) {
          return Error{"TravelTable: a travel distance of " + std::to_string(dist[vv] / 100.0) +
                       " m does not fit the table's 16-bit decimetres (at most 6553.4 m)"};
        }
        t->table_[t->packed(static_cast<std::int32_t>(s), v)] = static_cast<std::uint16_t>((dist[vv] + 5) / 10);
      }
      dist[vv] = kFar;
    }
  }
  return t;
}

}  // namespace commap::planning
