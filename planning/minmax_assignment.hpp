// The exact min-max path assignment of Region Mapping (seed 000, Algorithm 2 line 7, the MILP
// (5)-(12)): k followers at their start places and n_w waypoints; every waypoint goes to exactly
// one follower, each follower walks its waypoints as an open path from its start (no return),
// and the longest follower's travel is minimised (the multiple travelling salesman path problem).
//
// Method: a greedy start first (cheapest insertion for the max, then relocating single
// waypoints), so there is an answer whenever the budget ends. Then Held-Karp per follower (the
// best open path from its start covering each subset of the waypoints, ending anywhere); with
// those exact subset costs a local search moves and swaps waypoints between followers (a better
// answer should the budget end later); then a DP over subsets partitions the waypoints among
// the followers minimising the max (3^n_w per follower but the first and last), which proves
// the optimum.
// Fixed memory: every table is allocated by the constructor; solve() never allocates, also not
// on bad input (the error message is a FixedError, common/fixed_error.hpp, in the result).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "common/fixed_error.hpp"

namespace commap::planning {

// Asked now and then during the search; true stops it (the best assignment so far is returned).
// The same type as pm_planner.hpp's StopFn (a redeclaration of the same alias is legal C++).
using StopFn = bool (*)(void* context);

struct AssignmentBudget {
  // Work units the search after the greedy start may spend: one per Held-Karp relaxation
  // (k * n_w (n_w - 1) 2^(n_w - 2) in all), per move the subset search evaluates, and per
  // (subset, submask) pair of the partition DP ((k - 2) 3^n_w + 2^n_w). Reserved before it is
  // done, so work <= max_work always. The greedy start is always done and not counted. The
  // default is far above the largest instance (12 waypoints x 5 followers: about 2.3 million).
  std::uint64_t max_work = 100'000'000;
  StopFn stop = nullptr;  // optional, asked about every kStopEvery work units
  void* stop_ctx = nullptr;
};

enum class AssignStatus : std::uint8_t {
  kOk,
  kNoFollowers,        // followers == 0
  kTooManyFollowers,   // followers > kMaxFollowers
  kTooManyWaypoints,   // waypoints > kMaxWaypoints
  kBadMatrixSize,      // distance.size() != (followers + waypoints)^2
  kBadDistance,        // an entry is NaN, infinite or negative, or their sum overflows
};

struct MinMaxAssignment {
  static constexpr std::size_t kMaxWaypoints = 12;
  static constexpr std::size_t kMaxFollowers = 5;

  AssignStatus status = AssignStatus::kOk;
  // When status != kOk: names the input and what is wrong, e.g. "distance[3][5]: must be finite
  // and >= 0, got nan". Empty otherwise.
  FixedError error;

  std::size_t followers = 0, waypoints = 0;
  // Follower f visits waypoints order[f][0 .. count[f]) in that order; waypoint indices are
  // 0 .. waypoints - 1 (matrix node followers + i). A follower may get none (count 0, travel 0).
  std::array<std::array<std::uint8_t, kMaxWaypoints>, kMaxFollowers> order{};
  std::array<std::uint8_t, kMaxFollowers> count{};
  std::array<double, kMaxFollowers> travel{};  // d(start, w1) + d(w1, w2) + ...
  double max_travel = 0.0;                     // the objective: max over followers of travel
  bool proven_optimal = false;                 // false: the budget ended, the best found is given
  bool stopped = false;                        // the StopFn said stop (else, if not proven, max_work)

  // Work counters.
  std::uint64_t work = 0;             // work units spent (see AssignmentBudget)
  std::uint64_t improving_moves = 0;  // moves taken by the greedy's and the subset local searches
  double greedy_max_travel = 0.0;     // the greedy start's objective (an upper bound on the optimum)

  bool ok() const { return status == AssignStatus::kOk; }
  std::span<const std::uint8_t> path(std::size_t follower) const {
    return {order[follower].data(), count[follower]};
  }
};

class MinMaxAssigner {
 public:
  static constexpr std::size_t kMaxWaypoints = MinMaxAssignment::kMaxWaypoints;
  static constexpr std::size_t kMaxFollowers = MinMaxAssignment::kMaxFollowers;
  static constexpr std::uint64_t kStopEvery = 1u << 14;  // work units between StopFn calls

  // Allocates every table (about 1 MB: Held-Karp values and parents, per-subset costs, DP layers).
  MinMaxAssigner();
  ~MinMaxAssigner();
  MinMaxAssigner(const MinMaxAssigner&) = delete;
  MinMaxAssigner& operator=(const MinMaxAssigner&) = delete;

  // distance: row-major (followers + waypoints)^2, node order: the followers' starts 0 .. k-1,
  // then the waypoints k .. k + n_w - 1; distance[i * n + j] is the travel from node i to node j
  // (need not be symmetric). Every entry must be finite and >= 0 (also the unused ones: a start's
  // row to another start, the diagonal), and their sum finite (so no path sum overflows).
  // waypoints == 0 is valid (every follower stays).
  // Never allocates, never throws. Ties: the first optimum found, deterministically. Not
  // thread-safe: solve() works in the solver's tables (one solver per thread).
  MinMaxAssignment solve(std::span<const double> distance, std::size_t followers, std::size_t waypoints,
                         const AssignmentBudget& budget = {});

 private:
  struct Tables;
  std::unique_ptr<Tables> t_;
};

}  // namespace commap::planning
