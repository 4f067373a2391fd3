// The exact min-max path assignment (see minmax_assignment.hpp): greedy insertion start, then
// Held-Karp per follower, a local search over subsets, and a subset-partition DP, all in tables
// allocated at construction.
#include "planning/minmax_assignment.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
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
  // Partition DP: g[j * kSubsets + S], the best max over followers 0..j covering S.
  std::vector<double> g = std::vector<double>(kF * kSubsets);
  std::vector<std::uint8_t> popcount = std::vector<std::uint8_t>(kSubsets);
};

MinMaxAssigner::MinMaxAssigner() : t_(std::make_unique<Tables>()) {
  for (std::size_t s = 0; s < kSubsets; ++s) t_->popcount[s] = static_cast<std::uint8_t>(std::popcount(s));
}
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
// given the current paths (w in none of them).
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
          ++r.improving_moves;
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

// What the subset search reads of the Held-Karp tables (see Tables).
struct HeldKarp {
  const double* best;            // [f * kSubsets + S]
  const std::uint8_t* best_last; // [f * kSubsets + S]
  const std::uint8_t* parent;    // [(f * kSubsets + S) * kW + last]
};

// Follower f's best path over each subset[f], from the Held-Karp parents, into r.
void write_paths(const Instance& in, const HeldKarp& hk, const std::array<std::size_t, kF>& subset,
                 MinMaxAssignment& r) {
  for (std::size_t f = 0; f < in.k; ++f) {
    std::size_t sub = subset[f];
    const std::uint8_t* par = hk.parent + f * kSubsets * kW;
    const std::size_t len = static_cast<std::size_t>(std::popcount(sub));
    std::uint8_t last = hk.best_last[f * kSubsets + sub];
    for (std::size_t i = len; i-- > 0;) {
      r.order[f][i] = last;
      const std::uint8_t prev = par[sub * kW + last];
      sub ^= std::size_t{1} << last;
      last = prev;
    }
    r.count[f] = static_cast<std::uint8_t>(len);
  }
  finish(in, r);
}

// Local search over the followers' subsets with exact costs (best[f][S]): move one waypoint to
// another follower, or swap two between followers, while that improves (max, sum); the first
// improving move is taken. spend(units) false ends it (the budget), keeping what it reached.
template <typename Spend>
void improve_subsets(const Instance& in, const HeldKarp& hk, MinMaxAssignment& r, Spend& spend) {
  std::array<std::size_t, kF> subset{};
  for (std::size_t f = 0; f < in.k; ++f)
    for (std::uint8_t w : r.path(f)) subset[f] |= std::size_t{1} << w;
  auto cost = [&](std::size_t f, std::size_t s) { return hk.best[f * kSubsets + s]; };
  // (max, sum) with followers a and b given subsets sa and sb.
  auto score = [&](std::size_t a, std::size_t sa, std::size_t b, std::size_t sb, double& mx, double& sum) {
    mx = 0.0;
    sum = 0.0;
    for (std::size_t f = 0; f < in.k; ++f) {
      const double c = f == a ? cost(a, sa) : f == b ? cost(b, sb) : cost(f, subset[f]);
      mx = std::max(mx, c);
      sum += c;
    }
  };
  constexpr int kMaxMoves = 256;
  for (int moves = 0; moves < kMaxMoves && in.k > 1; ++moves) {
    double mx = 0.0, sum = 0.0;
    score(0, subset[0], 0, subset[0], mx, sum);
    bool improved = false;
    for (std::size_t a = 0; a < in.k && !improved; ++a) {
      for (std::size_t b = 0; b < in.k && !improved; ++b) {
        if (a == b) continue;
        if (!spend(in.nw)) goto done;
        for (std::size_t w = 0; w < in.nw && !improved; ++w) {
          const std::size_t bw = std::size_t{1} << w;
          if ((subset[a] & bw) == 0) continue;
          double m2 = 0.0, s2 = 0.0;
          score(a, subset[a] ^ bw, b, subset[b] | bw, m2, s2);  // move w from a to b
          if (better(m2, s2, mx, sum)) {
            subset[a] ^= bw;
            subset[b] |= bw;
            improved = true;
            break;
          }
          if (b < a) continue;  // swaps: each pair of followers once
          if (!spend(in.nw)) goto done;
          for (std::size_t v = 0; v < in.nw; ++v) {
            const std::size_t bv = std::size_t{1} << v;
            if ((subset[b] & bv) == 0) continue;
            score(a, (subset[a] ^ bw) | bv, b, (subset[b] ^ bv) | bw, m2, s2);
            if (better(m2, s2, mx, sum)) {
              subset[a] = (subset[a] ^ bw) | bv;
              subset[b] = (subset[b] ^ bv) | bw;
              improved = true;
              break;
            }
          }
        }
      }
    }
    if (improved) ++r.improving_moves;
    else break;
  }
done:
  write_paths(in, hk, subset, r);
}

}  // namespace

MinMaxAssignment MinMaxAssigner::solve(std::span<const double> distance, std::size_t followers, std::size_t waypoints,
                                       const AssignmentBudget& budget) {
  MinMaxAssignment r;
  r.followers = followers;
  r.waypoints = waypoints;
  if (followers == 0) {
    r.status = AssignStatus::kNoFollowers;
    r.error.set("followers: must be at least 1, got 0");
    return r;
  }
  if (followers > kMaxFollowers) {
    r.status = AssignStatus::kTooManyFollowers;
    r.error.set("followers: at most %zu, got %zu", kMaxFollowers, followers);
    return r;
  }
  if (waypoints > kMaxWaypoints) {
    r.status = AssignStatus::kTooManyWaypoints;
    r.error.set("waypoints: at most %zu, got %zu", kMaxWaypoints, waypoints);
    return r;
  }
  const std::size_t n = followers + waypoints;
  if (distance.size() != n * n) {
    r.status = AssignStatus::kBadMatrixSize;
    r.error.set("distance: %zu entries, expected (followers + waypoints)^2 = (%zu + %zu)^2 = %zu", distance.size(),
                followers, waypoints, n * n);
    return r;
  }
  // Every path's travel is a sum of distinct entries, so a finite total keeps every sum the
  // search forms finite (an infinite one would leave Held-Karp without a best end to follow).
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      const double v = distance[i * n + j];
      total += v;
      if (!std::isfinite(v) || v < 0.0) {
        r.status = AssignStatus::kBadDistance;
        r.error.set("distance[%zu][%zu]: must be finite and >= 0, got %g", i, j, v);
        return r;
      }
    }
  }

  if (!std::isfinite(total)) {
    r.status = AssignStatus::kBadDistance;
    r.error.set("distance: the entries sum to more than the largest double (path sums would overflow)");
    return r;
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
  const std::uint8_t* pop = t.popcount.data();

  // Held-Karp per follower, relaxing from each subset s (in increasing order, so every
  // dp[s][last] is final when s is reached) to each waypoint outside it.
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
      const std::size_t size = pop[s];
      double b = kInf;
      std::uint8_t bl = kFromStart;
      for (std::size_t bits = s; bits != 0; bits &= bits - 1) {
        const std::size_t last = static_cast<std::size_t>(std::countr_zero(bits));
        const double v = dp[s * kW + last];
        if (v < b) {
          b = v;
          bl = static_cast<std::uint8_t>(last);
        }
      }
      best[s] = b;
      best_last[s] = bl;
      if (s == full) continue;
      if (!spend(size * (waypoints - size))) return r;
      const std::size_t outside = full & ~s;
      for (std::size_t bits = s; bits != 0; bits &= bits - 1) {
        const std::size_t last = static_cast<std::size_t>(std::countr_zero(bits));
        const double v = dp[s * kW + last];
        const double* row = in.d + (in.k + last) * in.n + in.k;  // last -> waypoint j
        for (std::size_t nbits = outside; nbits != 0; nbits &= nbits - 1) {
          const std::size_t next = static_cast<std::size_t>(std::countr_zero(nbits));
          const std::size_t at = (s | (std::size_t{1} << next)) * kW + next;
          const double c = v + row[next];
          if (c < dp[at]) {
            dp[at] = c;
            par[at] = static_cast<std::uint8_t>(last);
          }
        }
      }
    }
  }

  // Every follower's best path for every subset is known: improve the incumbent by moving and
  // swapping waypoints between followers, each subset's cost and order now exact. Bounded by
  // the budget like the rest (one unit per move evaluated); what it reached stays the answer
  // if the budget ends later.
  const HeldKarp hk{t.best.data(), t.best_last.data(), t.parent.data()};
  improve_subsets(in, hk, r, spend);
  if (out_of_budget) return r;

  // Partition DP: g[j][s], the best max over followers 0..j covering s; layer j from layer
  // j - 1 by giving follower j each submask of s. The last follower only needs s = full. Only
  // the values are kept (a branch-free inner loop); the choices are found again afterwards.
  double opt = t.best[full];
  if (followers > 1) {
    std::copy(t.best.data(), t.best.data() + full + 1, t.g.data());
    for (std::size_t j = 1; j < followers; ++j) {
      const double* best = t.best.data() + j * kSubsets;
      const double* prev = t.g.data() + (j - 1) * kSubsets;
      double* cur = t.g.data() + j * kSubsets;
      const bool last_layer = j + 1 == followers;
      for (std::size_t s = last_layer ? full : 0; s <= full; ++s) {
        if (!spend(std::uint64_t{1} << pop[s])) return r;
        // Two running minima, alternating: the loop is bound by the latency of min, not by its
        // work (min is exact, so the order does not change the value).
        double b0 = std::max(prev[s], best[0]), b1 = b0;  // follower j takes nothing
        for (std::size_t sub = s; sub != 0;) {
          b0 = std::min(b0, std::max(prev[s ^ sub], best[sub]));
          sub = (sub - 1) & s;
          if (sub == 0) break;
          b1 = std::min(b1, std::max(prev[s ^ sub], best[sub]));
          sub = (sub - 1) & s;
        }
        cur[s] = std::min(b0, b1);
      }
      if (last_layer) opt = cur[full];
    }
  }

  // Rebuild: follower j's subset is the first submask (in the DP's order) reaching g[j][rest].
  std::size_t rest = full;
  std::array<std::size_t, kF> subset{};
  for (std::size_t j = followers; j-- > 1;) {
    const double* best = t.best.data() + j * kSubsets;
    const double* prev = t.g.data() + (j - 1) * kSubsets;
    const double target = j + 1 == followers ? opt : t.g[j * kSubsets + rest];
    std::size_t pick = 0;  // the empty subset, tried last by the DP
    for (std::size_t sub = rest; sub != 0; sub = (sub - 1) & rest) {
      if (std::max(prev[rest ^ sub], best[sub]) == target) {
        pick = sub;
        break;
      }
    }
    subset[j] = pick;
    rest ^= pick;
  }
  subset[0] = rest;
  write_paths(in, hk, subset, r);
  // Proven: the paths' travels are the DP's own sums (same terms, same order), so equal.
  r.proven_optimal = r.max_travel == opt;
  return r;
}

}  // namespace commap::planning
