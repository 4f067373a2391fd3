// The exact min-max path assignment (see minmax_assignment.hpp): greedy insertion start, then
// Held-Karp per follower and a subset-partition DP, all in tables allocated at construction.
#include "planning/minmax_assignment.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace commap::planning {

namespace {

constexpr std::size_t kW = MinMaxAssigner::kMaxWaypoints;
constexpr std::size_t kF = MinMaxAssigner::kMaxFollowers;
constexpr std::size_t kSubsets = std::size_t{1} << kW;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint8_t kFromStart = 0xFF;

}  // namespace

struct MinMaxAssigner::Tables {
  // Held-Karp of the follower being solved: dp[S * kW + last], the shortest open path from its
  // start visiting exactly S and ending at last (last in S).
  std::vector<double> dp = std::vector<double>(kSubsets * kW);
  // parent[(f * kSubsets + S) * kW + last]: the waypoint before last on that path (kFromStart).
  std::vector<std::uint8_t> parent = std::vector<std::uint8_t>(kF * kSubsets * kW);
  // best[f * kSubsets + S]: follower f's shortest open path covering S; best_last its end.
  std::vector<double> best = std::vector<double>(kF * kSubsets);
  std::vector<std::uint8_t> best_last = std::vector<std::uint8_t>(kF * kSubsets);
  // Partition DP: g[S], the best max over followers 0..j covering S (two layers, rolled), and
  // choice[j * kSubsets + S], the subset follower j takes there.
  std::vector<double> g_prev = std::vector<double>(kSubsets);
  std::vector<double> g_cur = std::vector<double>(kSubsets);
  std::vector<std::uint16_t> choice = std::vector<std::uint16_t>(kF * kSubsets);
};

MinMaxAssigner::MinMaxAssigner() : t_(std::make_unique<Tables>()) {}
MinMaxAssigner::~MinMaxAssigner() = default;

namespace {

// The problem as solve() sees it after validation.
struct Instance {
  const double* d;
  std::size_t k, nw, n;  // followers, waypoints, nodes
  double at(std::size_t i, std::size_t j) const { return d[i * n + j]; }
  double start_to(std::size_t f, std::size_t w) const { return at(f, k + w); }
  double between(std::size_t a, std::size_t b) const { return at(k + a, k + b); }
};

// Travel of follower f along path[0 .. len), summed in path order (the same order as Held-Karp's
// sums, so equal paths give bit-equal travels).
double path_travel(const Instance& in, std::size_t f, const std::uint8_t* path, std::size_t len) {
  if (len == 0) return 0.0;
  double t = in.start_to(f, path[0]);
  for (std::size_t i = 1; i < len; ++i) t += in.between(path[i - 1], path[i]);
  return t;
}

void finish(const Instance& in, MinMaxAssignment& r) {
  r.max_travel = 0.0;
  for (std::size_t f = 0; f < in.k; ++f) {
    r.travel[f] = path_travel(in, f, r.order[f].data(), r.count[f]);
    r.max_travel = std::max(r.max_travel, r.travel[f]);
  }
}

// Lexicographic (max, sum) of the travels: the local search accepts strict improvements only,
// so it terminates.
bool better(double max_a, double sum_a, double max_b, double sum_b) {
  if (max_a < max_b) return true;
  if (max_a > max_b) return false;
  return sum_a < sum_b - 1e-12 * std::max(1.0, std::abs(sum_b));
}

// Where waypoint w goes best: the follower and position minimising the resulting (max, sum),
// given the current paths (w in none of them). Returns false only when k == 0.
struct Insertion {
  std::size_t f = 0, pos = 0;
  double max = kInf, sum = kInf;
};

Insertion best_insertion(const Instance& in, const MinMaxAssignment& r, std::uint8_t w) {
  Insertion best;
  double total = 0.0;
  for (std::size_t f = 0; f < in.k; ++f) total += r.travel[f];
  for (std::size_t f = 0; f < in.k; ++f) {
    double others = 0.0;
    for (std::size_t g = 0; g < in.k; ++g)
      if (g != f) others = std::max(others, r.travel[g]);
    std::array<std::uint8_t, kW> buf{};
    const std::size_t len = r.count[f];
    for (std::size_t pos = 0; pos <= len; ++pos) {
      std::size_t o = 0;
      for (std::size_t i = 0; i < len; ++i) {
        if (i == pos) buf[o++] = w;
        buf[o++] = r.order[f][i];
      }
      if (pos == len) buf[o++] = w;
      const double t = path_travel(in, f, buf.data(), o);
      const double mx = std::max(others, t);
      const double sum = total - r.travel[f] + t;
      if (better(mx, sum, best.max, best.sum)) best = {f, pos, mx, sum};
    }
  }
  return best;
}

void insert_at(const Instance& in, MinMaxAssignment& r, const Insertion& at, std::uint8_t w) {
  auto& p = r.order[at.f];
  for (std::size_t i = r.count[at.f]; i > at.pos; --i) p[i] = p[i - 1];
  p[at.pos] = w;
  ++r.count[at.f];
  r.travel[at.f] = path_travel(in, at.f, p.data(), r.count[at.f]);
}

void remove_at(const Instance& in, MinMaxAssignment& r, std::size_t f, std::size_t pos) {
  auto& p = r.order[f];
  for (std::size_t i = pos; i + 1 < r.count[f]; ++i) p[i] = p[i + 1];
  --r.count[f];
  r.travel[f] = path_travel(in, f, p.data(), r.count[f]);
}

// Cheapest insertion for the min-max objective (each step the unassigned waypoint whose best
// insertion gives the smallest (max, sum)), then relocation of single waypoints while that
// improves (max, sum). At most kW^3 * kF evaluations per step: microseconds.
void greedy(const Instance& in, MinMaxAssignment& r) {
  bool assigned[kW] = {};
  for (std::size_t step = 0; step < in.nw; ++step) {
    Insertion pick;
    std::uint8_t pick_w = 0;
    for (std::size_t w = 0; w < in.nw; ++w) {
      if (assigned[w]) continue;
      const Insertion at = best_insertion(in, r, static_cast<std::uint8_t>(w));
      if (better(at.max, at.sum, pick.max, pick.sum)) {
        pick = at;
        pick_w = static_cast<std::uint8_t>(w);
      }
    }
    insert_at(in, r, pick, pick_w);
    assigned[pick_w] = true;
  }
  // Relocation: take a waypoint out, put it back where best_insertion says; keep it if better.
  constexpr int kMaxRounds = 200;
  for (int round = 0; round < kMaxRounds; ++round) {
    bool improved = false;
    for (std::size_t f = 0; f < in.k && !improved; ++f) {
      for (std::size_t pos = 0; pos < r.count[f] && !improved; ++pos) {
        double mx = 0.0, sum = 0.0;
        for (std::size_t g = 0; g < in.k; ++g) {
          mx = std::max(mx, r.travel[g]);
          sum += r.travel[g];
        }
        const MinMaxAssignment saved = r;
        const std::uint8_t w = r.order[f][pos];
        remove_at(in, r, f, pos);
        const Insertion at = best_insertion(in, r, w);
        if (better(at.max, at.sum, mx, sum)) {
          insert_at(in, r, at, w);
          ++r.greedy_moves;
          improved = true;
        } else {
          r = saved;
        }
      }
    }
    if (!improved) break;
  }
  finish(in, r);
}

}  // namespace

MinMaxAssignment MinMaxAssigner::solve(std::span<const double> distance, std::size_t followers, std::size_t waypoints,
                                       const AssignmentBudget& budget) {
  MinMaxAssignment r;
  r.followers = followers;
  r.waypoints = waypoints;
  if (followers == 0) {
    r.status = AssignStatus::kNoFollowers;
    std::snprintf(r.error.data(), r.error.size(), "followers: must be at least 1, got 0");
    return r;
  }
  if (followers > kMaxFollowers) {
    r.status = AssignStatus::kTooManyFollowers;
    std::snprintf(r.error.data(), r.error.size(), "followers: at most %zu, got %zu", kMaxFollowers, followers);
    return r;
  }
  if (waypoints > kMaxWaypoints) {
    r.status = AssignStatus::kTooManyWaypoints;
    std::snprintf(r.error.data(), r.error.size(), "waypoints: at most %zu, got %zu", kMaxWaypoints, waypoints);
    return r;
  }
  const std::size_t n = followers + waypoints;
  if (distance.size() != n * n) {
    r.status = AssignStatus::kBadMatrixSize;
    std::snprintf(r.error.data(), r.error.size(),
                  "distance: %zu entries, expected (followers + waypoints)^2 = (%zu + %zu)^2 = %zu", distance.size(),
                  followers, waypoints, n * n);
    return r;
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      const double v = distance[i * n + j];
      if (!std::isfinite(v) || v < 0.0) {
        r.status = AssignStatus::kBadDistance;
        std::snprintf(r.error.data(), r.error.size(), "distance[%zu][%zu]: must be finite and >= 0, got %g", i, j,
                      v);
        return r;
      }
    }
  }

  const Instance in{distance.data(), followers, waypoints, n};
  greedy(in, r);
  r.greedy_max_travel = r.max_travel;
  if (waypoints == 0) {
    r.proven_optimal = true;
    return r;
  }

  // The exact search. spend() reserves work before it is done, so work never exceeds max_work.
  std::uint64_t next_stop = kStopEvery;
  bool out_of_budget = false;
  auto spend = [&](std::uint64_t units) {
    if (r.work + units > budget.max_work) {
      out_of_budget = true;
      return false;
    }
    r.work += units;
    if (budget.stop != nullptr && r.work >= next_stop) {
      next_stop = r.work + kStopEvery;
      if (budget.stop(budget.stop_ctx)) {
        r.stopped = true;
        out_of_budget = true;
        return false;
      }
    }
    return true;
  };

  Tables& t = *t_;
  const std::size_t full = (std::size_t{1} << waypoints) - 1;

  // Held-Karp per follower.
  for (std::size_t f = 0; f < followers; ++f) {
    double* dp = t.dp.data();
    std::uint8_t* par = t.parent.data() + f * kSubsets * kW;
    double* best = t.best.data() + f * kSubsets;
    std::uint8_t* best_last = t.best_last.data() + f * kSubsets;
    std::fill(dp, dp + (full + 1) * kW, kInf);
    for (std::size_t w = 0; w < waypoints; ++w) {
      dp[(std::size_t{1} << w) * kW + w] = in.start_to(f, w);
      par[(std::size_t{1} << w) * kW + w] = kFromStart;
    }
    best[0] = 0.0;
    best_last[0] = kFromStart;
    for (std::size_t s = 1; s <= full; ++s) {
      const std::size_t size = static_cast<std::size_t>(std::popcount(s));
      // Every dp[s][last] with last in s is final here (its predecessors are smaller subsets).
      double b = kInf;
      std::uint8_t bl = kFromStart;
      for (std::size_t last = 0; last < waypoints; ++last) {
        if (((s >> last) & 1u) == 0) continue;
        const double v = dp[s * kW + last];
        if (v < b) {
          b = v;
          bl = static_cast<std::uint8_t>(last);
        }
      }
      best[s] = b;
      best_last[s] = bl;
      if (s == full) continue;
      if (!spend(size * (waypoints - size))) break;
      for (std::size_t last = 0; last < waypoints; ++last) {
        if (((s >> last) & 1u) == 0) continue;
        const double v = dp[s * kW + last];
        for (std::size_t next = 0; next < waypoints; ++next) {
          if ((s >> next) & 1u) continue;
          const std::size_t s2 = s | (std::size_t{1} << next);
          const double c = v + in.between(last, next);
          if (c < dp[s2 * kW + next]) {
            dp[s2 * kW + next] = c;
            par[s2 * kW + next] = static_cast<std::uint8_t>(last);
          }
        }
      }
    }
    if (out_of_budget) return r;
  }

  // Partition DP: followers 0..j cover S; layer j from layer j - 1 by giving follower j each
  // submask T of S. The last follower only needs S = full.
  std::uint16_t* choice = t.choice.data();
  double opt = 0.0;
  if (followers == 1) {
    opt = t.best[full];
  } else {
    std::copy(t.best.data(), t.best.data() + full + 1, t.g_prev.data());
    for (std::size_t j = 1; j < followers; ++j) {
      const double* best = t.best.data() + j * kSubsets;
      const bool last_layer = j + 1 == followers;
      for (std::size_t s = last_layer ? full : 0; s <= full; ++s) {
        if (!spend(std::uint64_t{1} << std::popcount(s))) return r;
        double b = kInf;
        std::size_t bt = 0;
        for (std::size_t sub = s;; sub = (sub - 1) & s) {
          const double v = std::max(t.g_prev[s ^ sub], best[sub]);
          if (v < b) {
            b = v;
            bt = sub;
          }
          if (sub == 0) break;
        }
        t.g_cur[s] = b;
        choice[j * kSubsets + s] = static_cast<std::uint16_t>(bt);
      }
      if (last_layer) opt = t.g_cur[full];
      std::swap(t.g_prev, t.g_cur);
    }
  }

  // Rebuild the paths: the subsets from the choices, each path from its Held-Karp parents.
  r.count = {};
  std::size_t rest = full;
  for (std::size_t j = followers; j-- > 0;) {
    std::size_t sub = j == 0 ? rest : choice[j * kSubsets + rest];
    rest ^= sub;
    const std::uint8_t* par = t.parent.data() + j * kSubsets * kW;
    const std::size_t len = static_cast<std::size_t>(std::popcount(sub));
    std::uint8_t last = t.best_last[j * kSubsets + sub];
    for (std::size_t i = len; i-- > 0;) {
      r.order[j][i] = last;
      const std::uint8_t prev = par[sub * kW + last];
      sub ^= std::size_t{1} << last;
      last = prev;
    }
    r.count[j] = static_cast<std::uint8_t>(len);
  }
  finish(in, r);
  (void)opt;  // equals r.max_travel: the same sums in the same order
  r.proven_optimal = true;
  return r;
}

}  // namespace commap::planning
