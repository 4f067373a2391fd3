// The open-path TSP on G2: Held-Karp, iterated 2-opt / Or-opt, and the 1-tree bound
// (open_path_tsp.hpp).
#include "planning/open_path_tsp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "common/rng.hpp"

namespace commap::planning {

namespace {


// The start is node -1: its costs are the start row.
struct Costs {
  const OpenPathInstance& p;
  std::int64_t operator()(int u, int v) const {
    return u < 0 ? p.start[static_cast<std::size_t>(v)] : p.at(static_cast<std::size_t>(u), static_cast<std::size_t>(v));
  }
};

struct Budget {
  std::uint64_t work = 0;
  std::uint64_t max_work = 0;
  StopFn stop = nullptr;
  void* ctx = nullptr;
  bool stopped = false;
  std::uint64_t next_poll = 0;
  // True when the search must end: the work is spent or the caller says stop (polled every
  // 65536 steps so the check costs nothing).
  bool spent() {
    if (stopped) return true;
    if (work >= max_work) return stopped = true;
    if (stop != nullptr && work >= next_poll) {
      next_poll = work + 65536;
      if (stop(ctx)) return stopped = true;
    }
    return false;
  }
};

std::int64_t path_cost(const Costs& c, const std::vector<int>& order) {
  std::int64_t s = 0;
  int prev = -1;
  for (const int v : order) {
    s += c(prev, v);
    prev = v;
  }
  return s;
}

// Held-Karp over subsets: dp[mask][j], the cheapest path from the start through mask ending at j.
// Returns false when the budget ended it.
bool held_karp(const OpenPathInstance& p, Budget& b, std::vector<int>& order, std::int64_t& cost) {
  const std::size_t n = p.n;
  const std::size_t full = std::size_t{1} << n;
  constexpr std::int32_t kInf = std::numeric_limits<std::int32_t>::max() / 2;
  std::vector<std::int32_t> dp(full * n, kInf);
  for (std::size_t j = 0; j < n; ++j) dp[(std::size_t{1} << j) * n + j] = p.start[j];
  for (std::size_t mask = 1; mask < full; ++mask) {
    if ((mask & 1023) == 0 && b.spent()) return false;
    const std::int32_t* row = &dp[mask * n];
    for (std::size_t j = 0; j < n; ++j) {
      const std::int32_t v = row[j];
      if (v >= kInf || !(mask >> j & 1)) continue;
      const std::int32_t* cj = &p.cost[j * n];
      for (std::size_t k = 0; k < n; ++k) {
        if (mask >> k & 1) continue;
        std::int32_t& t = dp[(mask | std::size_t{1} << k) * n + k];
        const std::int32_t nv = v + cj[k];
        if (nv < t) t = nv;
      }
      b.work += n;
    }
  }
  std::size_t mask = full - 1, last = 0;
  for (std::size_t j = 1; j < n; ++j)
    if (dp[mask * n + j] < dp[mask * n + last]) last = j;
  cost = dp[mask * n + last];
  order.assign(n, 0);
  for (std::size_t pos = n; pos-- > 0;) {
    order[pos] = static_cast<int>(last);
    const std::size_t prev_mask = mask & ~(std::size_t{1} << last);
    if (prev_mask == 0) break;
    for (std::size_t i = 0; i < n; ++i)
      if ((prev_mask >> i & 1) && dp[prev_mask * n + i] + p.at(i, last) == dp[mask * n + last]) {
        mask = prev_mask;
        last = i;
        break;
      }
  }
  return true;
}

std::vector<int> nearest_neighbour(const OpenPathInstance& p, const Costs& c, Budget& b) {
  std::vector<int> order;
  std::vector<char> used(p.n, 0);
  int cur = -1;
  for (std::size_t step = 0; step < p.n; ++step) {
    int best = -1;
    for (std::size_t v = 0; v < p.n; ++v)
      if (!used[v] && (best < 0 || c(cur, static_cast<int>(v)) < c(cur, best))) best = static_cast<int>(v);
    b.work += p.n;
    used[static_cast<std::size_t>(best)] = 1;
    order.push_back(best);
    cur = best;
  }
  return order;
}

// One improving 2-opt move (reverse order[i..j]); false when none improves.
bool two_opt(const Costs& c, std::vector<int>& o, Budget& b) {
  const std::size_t n = o.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int a = i == 0 ? -1 : o[i - 1], x = o[i];
    for (std::size_t j = i + 1; j < n; ++j) {
      const int y = o[j];
      const bool tail = j + 1 < n;
      const std::int64_t old_c = c(a, x) + (tail ? c(y, o[j + 1]) : 0);
      const std::int64_t new_c = c(a, y) + (tail ? c(x, o[j + 1]) : 0);
      if (new_c < old_c) {
        std::reverse(o.begin() + static_cast<std::ptrdiff_t>(i), o.begin() + static_cast<std::ptrdiff_t>(j) + 1);
        return true;
      }
    }
    b.work += n;
    if (b.spent()) return false;
  }
  return false;
}

// One improving Or-opt move: a segment of 1 to 3 nodes moved elsewhere, either way round.
bool or_opt(const Costs& c, std::vector<int>& o, Budget& b) {
  const std::size_t n = o.size();
  std::vector<int> rest;
  for (std::size_t len = 1; len <= 3 && len < n; ++len) {
    for (std::size_t i = 0; i + len <= n; ++i) {
      const int prev = i == 0 ? -1 : o[i - 1];
      const int s0 = o[i], s1 = o[i + len - 1];
      const bool has_next = i + len < n;
      const int next = has_next ? o[i + len] : 0;
      const std::int64_t removed = c(prev, s0) + (has_next ? c(s1, next) - c(prev, next) : 0);
      // Insert between position q-1 and q of the path without the segment (q = 0: after the
      // start; q = its size: at the end).
      rest.assign(o.begin(), o.begin() + static_cast<std::ptrdiff_t>(i));
      rest.insert(rest.end(), o.begin() + static_cast<std::ptrdiff_t>(i + len), o.end());
      for (std::size_t q = 0; q <= rest.size(); ++q) {
        if (q == i) continue;  // where it was
        const int x = q == 0 ? -1 : rest[q - 1];
        const bool has_y = q < rest.size();
        const int y = has_y ? rest[q] : 0;
        for (int rev = 0; rev < 2; ++rev) {
          const int first = rev ? s1 : s0, last = rev ? s0 : s1;
          const std::int64_t added = c(x, first) + (has_y ? c(last, y) - c(x, y) : 0);
          if (added < removed) {
            std::vector<int> seg(o.begin() + static_cast<std::ptrdiff_t>(i), o.begin() + static_cast<std::ptrdiff_t>(i + len));
            if (rev) std::reverse(seg.begin(), seg.end());
            rest.insert(rest.begin() + static_cast<std::ptrdiff_t>(q), seg.begin(), seg.end());
            o = rest;
            return true;
          }
        }
      }
      b.work += rest.size() * 2;
      if (b.spent()) return false;
    }
  }
  return false;
}

void local_search(const Costs& c, std::vector<int>& o, Budget& b) {
  while (!b.spent()) {
    if (two_opt(c, o, b)) continue;
    if (or_opt(c, o, b)) continue;
    break;
  }
}

// Held-Karp's 1-tree bound for the open path: the path from the start S is a tour through a
// dummy D joined to S and to the path's end at cost 0; a tour is a spanning tree of S and the
// nodes plus D's two edges, so the tree plus D-S plus D's cheapest other edge, under node
// penalties pi, bounds it from below. Subgradient ascent on pi (Held and Karp 1971).
double one_tree_bound(const OpenPathInstance& p, std::size_t iterations, double upper, Budget& b) {
  const std::size_t n = p.n, m = n + 1;  // index n is the start
  auto base = [&](std::size_t u, std::size_t v) -> double {
    if (u == n) return p.start[v];
    if (v == n) return p.start[u];
    return p.at(u, v);
  };
  std::vector<double> pi(m, 0.0), key(m);
  std::vector<int> parent(m), deg(m);
  std::vector<char> in(m);
  double best = -std::numeric_limits<double>::infinity(), lambda = 2.0;
  std::size_t since_better = 0;
  for (std::size_t it = 0; it < iterations; ++it) {
    if (b.spent()) break;
    std::fill(key.begin(), key.end(), std::numeric_limits<double>::infinity());
    std::fill(in.begin(), in.end(), 0);
    std::fill(deg.begin(), deg.end(), 0);
    key[n] = 0;
    parent[n] = -1;
    double tree = 0;
    for (std::size_t step = 0; step < m; ++step) {
      std::size_t u = m;
      for (std::size_t v = 0; v < m; ++v)
        if (!in[v] && (u == m || key[v] < key[u])) u = v;
      in[u] = 1;
      tree += key[u];
      if (parent[u] >= 0) {
        ++deg[u];
        ++deg[static_cast<std::size_t>(parent[u])];
      }
      for (std::size_t v = 0; v < m; ++v) {
        if (in[v]) continue;
        const double w = base(u, v) + pi[u] + pi[v];
        if (w < key[v]) key[v] = w, parent[v] = static_cast<int>(u);
      }
    }
    b.work += m * m;
    std::size_t dmin = 0;
    for (std::size_t v = 1; v < n; ++v)
      if (pi[v] < pi[dmin]) dmin = v;
    ++deg[n];
    ++deg[dmin];
    const double value = tree + pi[n] + pi[dmin] - 2.0 * std::accumulate(pi.begin(), pi.end(), 0.0);
    if (value > best + 1e-9) best = value, since_better = 0;
    else if (++since_better >= 10) lambda /= 2, since_better = 0;
    double norm = 0;
    for (std::size_t v = 0; v < m; ++v) norm += static_cast<double>((deg[v] - 2) * (deg[v] - 2));
    if (norm == 0 || best >= upper - 1e-9 || lambda < 1e-6) break;  // a tour, or the bound meets the path
    const double t = lambda * std::max(upper - value, 1e-3 * (1.0 + std::abs(value))) / norm;
    for (std::size_t v = 0; v < m; ++v) pi[v] += t * (deg[v] - 2);
  }
  return best;
}

std::int64_t round_up(double bound) { return static_cast<std::int64_t>(std::ceil(bound - 1e-6)); }

std::size_t default_iterations(std::size_t n) { return std::min<std::size_t>(2000, 50 + 5 * n); }

}  // namespace

Status check_open_path_instance(const OpenPathInstance& p) {
  if (p.n > kMaxOpenPathNodes) return Error{"more than " + std::to_string(kMaxOpenPathNodes) + " nodes"};
  if (p.cost.size() != p.n * p.n || p.start.size() != p.n) return Error{"the cost matrix or start row does not have n entries"};
  for (std::size_t i = 0; i < p.n; ++i) {
    if (p.start[i] < 0 || p.start[i] > 1000000) return Error{"start cost of node " + std::to_string(i) + " is outside 0..1e6"};
    for (std::size_t j = 0; j < p.n; ++j) {
      const std::int32_t v = p.at(i, j);
      if (v < 0 || v > 1000000) return Error{"cost " + std::to_string(i) + "-" + std::to_string(j) + " is outside 0..1e6"};
      if (v != p.at(j, i)) return Error{"costs " + std::to_string(i) + "-" + std::to_string(j) + " are not symmetric"};
    }
  }
  return Done{};
}

std::int64_t open_path_cost(const OpenPathInstance& p, const std::vector<int>& order) {
  return path_cost(Costs{p}, order);
}

std::int64_t open_path_lower_bound(const OpenPathInstance& p, std::size_t iterations, std::uint64_t* work) {
  if (p.n == 0) return 0;
  Budget b;
  b.max_work = std::numeric_limits<std::uint64_t>::max();
  // Without an upper bound the step uses the nearest-neighbour path's cost.
  Budget nb;
  nb.max_work = b.max_work;
  const Costs c{p};
  const double upper = static_cast<double>(path_cost(c, nearest_neighbour(p, c, nb)));
  const std::int64_t lb = round_up(one_tree_bound(p, iterations, upper, b));
  if (work != nullptr) *work = b.work + nb.work;
  return lb;
}

Result<OpenPathResult> solve_open_path(const OpenPathInstance& p, const OpenPathOptions& o) {
  if (Status s = check_open_path_instance(p); !s) return Error{"open path: " + s.error().message};
  OpenPathResult r;
  Budget b;
  b.max_work = o.max_work;
  b.stop = o.stop;
  b.ctx = o.stop_ctx;
  if (p.n == 0) {
    r.optimal = true;
    r.method = "empty";
    return r;
  }
  const Costs c{p};
  if (p.n <= std::min(o.exact_max_nodes, kMaxExactNodes)) {
    std::int64_t cost = 0;
    if (held_karp(p, b, r.order, cost)) {
      r.cost = r.lower_bound = cost;
      r.optimal = true;
      r.method = "held-karp";
      r.work = b.work;
      return r;
    }
    b.stopped = false;  // the heuristic below still gives an answer, with what budget is left
    b.max_work = b.work + std::max<std::uint64_t>(b.max_work - std::min(b.max_work, b.work), 100000);
  }
  r.method = "local-search";
  std::vector<int> cur = nearest_neighbour(p, c, b);
  local_search(c, cur, b);
  std::vector<int> best = cur;
  std::int64_t best_cost = path_cost(c, best);
  const std::size_t iterations = o.bound_iterations > 0 ? o.bound_iterations : default_iterations(p.n);
  // The bound gets its own share of the work: a heuristic that ran out must still report one.
  Budget bb;
  bb.max_work = std::max<std::uint64_t>(o.max_work / 2, static_cast<std::uint64_t>(p.n + 1) * (p.n + 1) * 20);
  bb.stop = o.stop;
  bb.ctx = o.stop_ctx;
  r.lower_bound = std::min(best_cost, round_up(one_tree_bound(p, iterations, static_cast<double>(best_cost), bb)));
  // Iterated local search: a double-bridge kick of the best path, then local search; keep it if
  // cheaper. Ends when the bound is met or the budget is spent.
  SplitMix64 rng(o.seed);
  const std::size_t n = p.n;
  std::size_t kicks = 0, last_gain = 0;
  const std::size_t patience = 200 + 20 * n;  // kicks without a gain before giving up
  while (best_cost > r.lower_bound && n >= 4 && kicks - last_gain < patience && !b.spent()) {
    std::size_t cut[3];
    for (std::size_t& x : cut) x = 1 + static_cast<std::size_t>(rng.next() % (n - 1));
    std::sort(cut, cut + 3);
    ++kicks;
    b.work += 1;
    if (cut[0] == cut[1] || cut[1] == cut[2]) continue;
    cur.clear();
    cur.insert(cur.end(), best.begin(), best.begin() + static_cast<std::ptrdiff_t>(cut[0]));
    cur.insert(cur.end(), best.begin() + static_cast<std::ptrdiff_t>(cut[1]), best.begin() + static_cast<std::ptrdiff_t>(cut[2]));
    cur.insert(cur.end(), best.begin() + static_cast<std::ptrdiff_t>(cut[0]), best.begin() + static_cast<std::ptrdiff_t>(cut[1]));
    cur.insert(cur.end(), best.begin() + static_cast<std::ptrdiff_t>(cut[2]), best.end());
    b.work += n;
    local_search(c, cur, b);
    const std::int64_t cc = path_cost(c, cur);
    if (cc < best_cost) best_cost = cc, best = cur, last_gain = kicks;
  }
  r.order = std::move(best);
  r.cost = best_cost;
  r.optimal = r.cost <= r.lower_bound;
  r.stopped = b.stopped && !r.optimal;
  r.work = b.work + bb.work;
  return r;
}

}  // namespace commap::planning
