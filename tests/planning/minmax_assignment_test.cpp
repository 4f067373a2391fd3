// Tests of the exact min-max path assignment: the optimum against brute force (every assignment
// and every order) on random asymmetric and Euclidean instances, against the seed's MILP solved
// by glpsol, edge cases (no waypoint, one follower, more followers than waypoints, ties), bad
// input, the budget and StopFn, determinism, and no allocation in solve().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "common/rng.hpp"
#include "planning/minmax_assignment.hpp"
#include "tests/planning/milp_writer.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

using commap::test::HeapTripwire;

struct Problem {
  std::size_t k = 0, nw = 0;
  std::vector<double> d;  // (k + nw)^2, row-major
  double at(std::size_t i, std::size_t j) const { return d[i * (k + nw) + j]; }
};

// Random asymmetric distances in [0, 10), the diagonal too.
Problem random_asymmetric(std::size_t k, std::size_t nw, SplitMix64& rng) {
  Problem p{k, nw, {}};
  p.d.resize((k + nw) * (k + nw));
  for (double& v : p.d) v = 10.0 * rng.uniform();
  return p;
}

// Points uniform in a 20 m square, Euclidean distances.
Problem random_euclidean(std::size_t k, std::size_t nw, SplitMix64& rng) {
  const std::size_t n = k + nw;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 20.0 * rng.uniform();
    y[i] = 20.0 * rng.uniform();
  }
  Problem p{k, nw, std::vector<double>(n * n)};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) p.d[i * n + j] = std::hypot(x[i] - x[j], y[i] - y[j]);
  return p;
}

// Travel of follower f along the waypoints of path, summed in path order.
double travel(const Problem& p, std::size_t f, const std::vector<int>& path) {
  double t = 0.0;
  std::size_t at = f;
  for (int w : path) {
    t += p.at(at, p.k + static_cast<std::size_t>(w));
    at = p.k + static_cast<std::size_t>(w);
  }
  return t;
}

// Brute force, independent of the solver's method: for each follower and subset of waypoints the
// best order by trying every permutation, then every assignment of waypoints to followers (k^nw).
double brute_force(const Problem& p) {
  const std::size_t subsets = std::size_t{1} << p.nw;
  std::vector<double> best(p.k * subsets, std::numeric_limits<double>::infinity());
  for (std::size_t f = 0; f < p.k; ++f) {
    for (std::size_t s = 0; s < subsets; ++s) {
      std::vector<int> path;
      for (std::size_t w = 0; w < p.nw; ++w)
        if ((s >> w) & 1u) path.push_back(static_cast<int>(w));
      do {
        best[f * subsets + s] = std::min(best[f * subsets + s], travel(p, f, path));
      } while (std::next_permutation(path.begin(), path.end()));
    }
  }
  double opt = std::numeric_limits<double>::infinity();
  std::vector<std::size_t> owner(p.nw, 0);
  for (;;) {
    std::vector<std::size_t> mask(p.k, 0);
    for (std::size_t w = 0; w < p.nw; ++w) mask[owner[w]] |= std::size_t{1} << w;
    double mx = 0.0;
    for (std::size_t f = 0; f < p.k; ++f) mx = std::max(mx, best[f * subsets + mask[f]]);
    opt = std::min(opt, mx);
    std::size_t i = 0;
    while (i < p.nw && ++owner[i] == p.k) owner[i++] = 0;
    if (i == p.nw) break;
  }
  return opt;
}

// The result is a real assignment of p: every waypoint exactly once, the travels and the max
// are those of the paths given.
void expect_valid(const Problem& p, const MinMaxAssignment& r) {
  ASSERT_TRUE(r.ok()) << r.error.c_str();
  EXPECT_EQ(r.followers, p.k);
  EXPECT_EQ(r.waypoints, p.nw);
  std::vector<int> seen(p.nw, 0);
  double mx = 0.0;
  for (std::size_t f = 0; f < p.k; ++f) {
    std::vector<int> path;
    for (std::uint8_t w : r.path(f)) {
      ASSERT_LT(w, p.nw);
      ++seen[w];
      path.push_back(w);
    }
    EXPECT_DOUBLE_EQ(r.travel[f], travel(p, f, path)) << "follower " << f;
    mx = std::max(mx, travel(p, f, path));
  }
  for (std::size_t w = 0; w < p.nw; ++w) EXPECT_EQ(seen[w], 1) << "waypoint " << w;
  EXPECT_DOUBLE_EQ(r.max_travel, mx);
  EXPECT_LE(r.max_travel, r.greedy_max_travel * (1.0 + 1e-12));
}

MinMaxAssigner& assigner() {
  static MinMaxAssigner a;
  return a;
}

TEST(MinMaxAssignment, MatchesBruteForceOnRandomAsymmetricInstances) {
  SplitMix64 rng(11);
  int instances = 0;
  for (std::size_t k = 1; k <= 3; ++k) {
    for (std::size_t nw = 0; nw <= 6; ++nw) {
      for (int rep = 0; rep < 8; ++rep, ++instances) {
        const Problem p = random_asymmetric(k, nw, rng);
        const MinMaxAssignment r = assigner().solve(p.d, k, nw);
        expect_valid(p, r);
        EXPECT_TRUE(r.proven_optimal);
        EXPECT_NEAR(r.max_travel, brute_force(p), 1e-9) << "k " << k << " nw " << nw << " rep " << rep;
      }
    }
  }
  EXPECT_EQ(instances, 3 * 7 * 8);
}

TEST(MinMaxAssignment, MatchesBruteForceOnRandomEuclideanInstances) {
  SplitMix64 rng(12);
  for (std::size_t k = 1; k <= 3; ++k) {
    for (std::size_t nw = 1; nw <= 6; ++nw) {
      for (int rep = 0; rep < 8; ++rep) {
        const Problem p = random_euclidean(k, nw, rng);
        const MinMaxAssignment r = assigner().solve(p.d, k, nw);
        expect_valid(p, r);
        EXPECT_TRUE(r.proven_optimal);
        EXPECT_NEAR(r.max_travel, brute_force(p), 1e-9) << "k " << k << " nw " << nw << " rep " << rep;
      }
    }
  }
}

TEST(MinMaxAssignment, MatchesBruteForceOnEightWaypointsAndFiveFollowers) {
  SplitMix64 rng(13);
  for (int rep = 0; rep < 3; ++rep) {
    const Problem p = rep == 1 ? random_asymmetric(5, 8, rng) : random_euclidean(3 + rep, 8, rng);
    const MinMaxAssignment r = assigner().solve(p.d, p.k, p.nw);
    expect_valid(p, r);
    EXPECT_TRUE(r.proven_optimal);
    EXPECT_NEAR(r.max_travel, brute_force(p), 1e-9) << "rep " << rep;
  }
}

TEST(MinMaxAssignment, OneFollowerOnALineVisitsInOrder) {
  // Start at 0, waypoints at 3, 1, 2 on a line: the best open path is 1, 2, 3 (travel 3).
  const double pos[] = {0.0, 3.0, 1.0, 2.0};
  Problem p{1, 3, std::vector<double>(16)};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) p.d[static_cast<std::size_t>(i * 4 + j)] = std::abs(pos[i] - pos[j]);
  const MinMaxAssignment r = assigner().solve(p.d, 1, 3);
  expect_valid(p, r);
  ASSERT_EQ(r.count[0], 3);
  EXPECT_EQ(r.order[0][0], 1);
  EXPECT_EQ(r.order[0][1], 2);
  EXPECT_EQ(r.order[0][2], 0);
  EXPECT_DOUBLE_EQ(r.max_travel, 3.0);
  EXPECT_TRUE(r.proven_optimal);
}

TEST(MinMaxAssignment, DirectionOfAnAsymmetricMatrixCounts) {
  // One follower, two waypoints: start->a 1, a->b 1, but b->a 100 and start->b 5. The open path
  // start, a, b costs 2; start, b, a costs 105. With the matrix transposed the answer flips.
  Problem p{1, 2, {0, 1, 5, /**/ 0, 0, 1, /**/ 0, 100, 0}};
  MinMaxAssignment r = assigner().solve(p.d, 1, 2);
  expect_valid(p, r);
  EXPECT_EQ(r.order[0][0], 0);
  EXPECT_DOUBLE_EQ(r.max_travel, 2.0);
  Problem q{1, 2, {0, 0, 0, /**/ 1, 0, 100, /**/ 5, 1, 0}};  // p transposed
  r = assigner().solve(q.d, 1, 2);
  expect_valid(q, r);
  // start->a 0 (q[0][1]), a->b 100, start->b 0, b->a 1: start, b, a costs 1.
  EXPECT_EQ(r.order[0][0], 1);
  EXPECT_DOUBLE_EQ(r.max_travel, 1.0);
}

TEST(MinMaxAssignment, TwoClustersGoToTheirNearFollowers) {
  // Starts at x = 0 and x = 100; waypoints at 1, 2, 3 and 97, 98, 99 (interleaved in the input).
  const double pos[] = {0, 100, 1, 98, 2, 97, 3, 99};
  const std::size_t n = 8;
  Problem p{2, 6, std::vector<double>(n * n)};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) p.d[i * n + j] = std::abs(pos[i] - pos[j]);
  const MinMaxAssignment r = assigner().solve(p.d, 2, 6);
  expect_valid(p, r);
  EXPECT_DOUBLE_EQ(r.max_travel, 3.0);
  EXPECT_DOUBLE_EQ(r.travel[0], 3.0);
  EXPECT_DOUBLE_EQ(r.travel[1], 3.0);
  for (std::uint8_t w : r.path(0)) EXPECT_EQ(w % 2, 0) << "waypoint " << int{w};
}

TEST(MinMaxAssignment, NoWaypointsIsValidAndEveryFollowerStays) {
  for (std::size_t k = 1; k <= 5; ++k) {
    Problem p{k, 0, std::vector<double>(k * k, 1.0)};
    const MinMaxAssignment r = assigner().solve(p.d, k, 0);
    expect_valid(p, r);
    EXPECT_TRUE(r.proven_optimal);
    EXPECT_EQ(r.max_travel, 0.0);
    for (std::size_t f = 0; f < k; ++f) EXPECT_EQ(r.count[f], 0);
  }
}

TEST(MinMaxAssignment, MoreFollowersThanWaypointsLeavesSomeIdle) {
  SplitMix64 rng(14);
  for (int rep = 0; rep < 10; ++rep) {
    const Problem p = random_euclidean(5, 2, rng);
    const MinMaxAssignment r = assigner().solve(p.d, 5, 2);
    expect_valid(p, r);
    EXPECT_NEAR(r.max_travel, brute_force(p), 1e-9);
    int idle = 0;
    for (std::size_t f = 0; f < 5; ++f) idle += r.count[f] == 0 ? 1 : 0;
    EXPECT_GE(idle, 3);
  }
}

TEST(MinMaxAssignment, TiesGiveAnOptimumDeterministically) {
  // Every distance 1: the optimum spreads the 6 waypoints 2, 2, 2 over 3 followers (travel 2).
  Problem p{3, 6, std::vector<double>(81, 1.0)};
  const MinMaxAssignment a = assigner().solve(p.d, 3, 6);
  expect_valid(p, a);
  EXPECT_DOUBLE_EQ(a.max_travel, 2.0);
  MinMaxAssigner other;
  const MinMaxAssignment b = other.solve(p.d, 3, 6);
  EXPECT_EQ(a.order, b.order);
  EXPECT_EQ(a.count, b.count);
  // All zero: every assignment is optimal (0).
  Problem z{2, 4, std::vector<double>(36, 0.0)};
  const MinMaxAssignment c = assigner().solve(z.d, 2, 4);
  expect_valid(z, c);
  EXPECT_EQ(c.max_travel, 0.0);
}

TEST(MinMaxAssignment, LargestInstanceIsProvenAndNoWorseThanGreedyOrRandomAssignments) {
  SplitMix64 rng(15);
  const Problem p = random_euclidean(5, 12, rng);
  const MinMaxAssignment r = assigner().solve(p.d, 5, 12);
  expect_valid(p, r);
  EXPECT_TRUE(r.proven_optimal);
  EXPECT_LE(r.work, AssignmentBudget{}.max_work);
  // Random assignments and orders never beat the optimum.
  for (int rep = 0; rep < 2000; ++rep) {
    std::vector<std::vector<int>> paths(5);
    std::vector<int> w(12);
    std::iota(w.begin(), w.end(), 0);
    for (std::size_t i = 11; i > 0; --i) std::swap(w[i], w[rng.next() % (i + 1)]);
    for (int x : w) paths[rng.next() % 5].push_back(x);
    double mx = 0.0;
    for (std::size_t f = 0; f < 5; ++f) mx = std::max(mx, travel(p, f, paths[f]));
    ASSERT_GE(mx, r.max_travel);
  }
}

TEST(MinMaxAssignment, BadInputIsRefusedWithAMessage) {
  MinMaxAssigner& a = assigner();
  std::vector<double> d(9, 1.0);
  MinMaxAssignment r = a.solve(d, 0, 3);
  EXPECT_EQ(r.status, AssignStatus::kNoFollowers);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(std::string(r.error.view()).find("followers"), std::string::npos) << r.error.c_str();

  std::vector<double> big(36, 1.0);
  r = a.solve(big, 6, 0);
  EXPECT_EQ(r.status, AssignStatus::kTooManyFollowers);
  EXPECT_NE(std::string(r.error.view()).find("at most 5, got 6"), std::string::npos) << r.error.c_str();

  std::vector<double> many(14 * 14, 1.0);
  r = a.solve(many, 1, 13);
  EXPECT_EQ(r.status, AssignStatus::kTooManyWaypoints);
  EXPECT_NE(std::string(r.error.view()).find("at most 12, got 13"), std::string::npos) << r.error.c_str();

  r = a.solve(d, 1, 3);  // 9 entries, 16 expected
  EXPECT_EQ(r.status, AssignStatus::kBadMatrixSize);
  EXPECT_NE(std::string(r.error.view()).find("9 entries"), std::string::npos) << r.error.c_str();
  r = a.solve({}, 1, 0);
  EXPECT_EQ(r.status, AssignStatus::kBadMatrixSize);

  std::vector<double> m(16, 1.0);
  m[1 * 4 + 2] = std::numeric_limits<double>::quiet_NaN();
  r = a.solve(m, 1, 3);
  EXPECT_EQ(r.status, AssignStatus::kBadDistance);
  EXPECT_NE(std::string(r.error.view()).find("distance[1][2]"), std::string::npos) << r.error.c_str();
  EXPECT_NE(std::string(r.error.view()).find("nan"), std::string::npos) << r.error.c_str();
  m[1 * 4 + 2] = -0.5;
  r = a.solve(m, 1, 3);
  EXPECT_EQ(r.status, AssignStatus::kBadDistance);
  EXPECT_NE(std::string(r.error.view()).find("got -0.5"), std::string::npos) << r.error.c_str();
  m[1 * 4 + 2] = std::numeric_limits<double>::infinity();
  r = a.solve(m, 1, 3);
  EXPECT_EQ(r.status, AssignStatus::kBadDistance);
  // Each entry finite, but a path's sum would overflow.
  m[1 * 4 + 2] = 1e308;
  m[2 * 4 + 3] = 1e308;
  r = a.solve(m, 1, 3);
  EXPECT_EQ(r.status, AssignStatus::kBadDistance);
  EXPECT_NE(std::string(r.error.view()).find("overflow"), std::string::npos) << r.error.c_str();
  m[2 * 4 + 3] = 1.0;
  r = a.solve(m, 1, 3);  // 1e308 alone is fine
  EXPECT_TRUE(r.ok()) << r.error.c_str();
  m[1 * 4 + 2] = 1.0;
  r = a.solve(m, 1, 3);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.error.empty());
}

TEST(MinMaxAssignment, WorkLimitReturnsTheBestFoundUnproven) {
  SplitMix64 rng(16);
  const Problem p = random_euclidean(3, 10, rng);
  const MinMaxAssignment full = assigner().solve(p.d, 3, 10);
  ASSERT_TRUE(full.proven_optimal);
  // Held-Karp alone is 3 followers x 10 * 9 * 2^8 relaxations; below that only the greedy
  // start exists, above it the subset search may have improved on it.
  const std::uint64_t held_karp = 3 * 10 * 9 * 256;
  for (std::uint64_t limit : {std::uint64_t{0}, std::uint64_t{10}, held_karp - 1, held_karp + 500, full.work / 2,
                              full.work - 1}) {
    AssignmentBudget budget;
    budget.max_work = limit;
    const MinMaxAssignment r = assigner().solve(p.d, 3, 10, budget);
    expect_valid(p, r);
    EXPECT_FALSE(r.proven_optimal) << "limit " << limit;
    EXPECT_FALSE(r.stopped);
    EXPECT_LE(r.work, limit);
    if (limit < held_karp) {
      EXPECT_DOUBLE_EQ(r.max_travel, r.greedy_max_travel) << "limit " << limit;
    }
    EXPECT_LE(r.max_travel, r.greedy_max_travel);
    EXPECT_GE(r.max_travel, full.max_travel);
  }
  AssignmentBudget exact;
  exact.max_work = full.work;  // exactly enough
  const MinMaxAssignment r = assigner().solve(p.d, 3, 10, exact);
  EXPECT_TRUE(r.proven_optimal);
  EXPECT_EQ(r.max_travel, full.max_travel);
  EXPECT_EQ(r.work, full.work);
}

TEST(MinMaxAssignment, SubsetSearchImprovesOnTheGreedyStartWhenThePartitionIsCutShort) {
  // With Held-Karp done but not the partition DP, the answer is the greedy start improved by
  // moves and swaps with exact per-subset costs: never worse, on these instances often better.
  SplitMix64 rng(20);
  const std::uint64_t held_karp = 5 * 12 * 11 * 1024;
  int improved = 0;
  for (int rep = 0; rep < 10; ++rep) {
    const Problem p = random_euclidean(5, 12, rng);
    AssignmentBudget budget;
    budget.max_work = held_karp + 20000;
    const MinMaxAssignment r = assigner().solve(p.d, 5, 12, budget);
    expect_valid(p, r);
    EXPECT_FALSE(r.proven_optimal);
    const MinMaxAssignment opt = assigner().solve(p.d, 5, 12);
    EXPECT_GE(r.max_travel, opt.max_travel);
    EXPECT_LE(r.max_travel, r.greedy_max_travel);
    improved += r.max_travel < r.greedy_max_travel ? 1 : 0;
  }
  EXPECT_GE(improved, 2);
}

struct StopAfter {
  int calls = 0;
  int stop_at = 0;
};
bool stop_after(void* ctx) {
  auto* s = static_cast<StopAfter*>(ctx);
  return ++s->calls >= s->stop_at;
}

TEST(MinMaxAssignment, StopFnIsAskedAndStopsTheSearch) {
  SplitMix64 rng(17);
  const Problem p = random_euclidean(5, 12, rng);
  StopAfter never{0, 1 << 30};
  AssignmentBudget budget;
  budget.stop = stop_after;
  budget.stop_ctx = &never;
  const MinMaxAssignment full = assigner().solve(p.d, 5, 12, budget);
  EXPECT_TRUE(full.proven_optimal);
  EXPECT_FALSE(full.stopped);
  EXPECT_GE(static_cast<std::uint64_t>(never.calls), full.work / MinMaxAssigner::kStopEvery - 1);

  StopAfter soon{0, 3};
  budget.stop_ctx = &soon;
  const MinMaxAssignment r = assigner().solve(p.d, 5, 12, budget);
  expect_valid(p, r);
  EXPECT_EQ(soon.calls, 3);
  EXPECT_TRUE(r.stopped);
  EXPECT_FALSE(r.proven_optimal);
  EXPECT_LT(r.work, 4 * MinMaxAssigner::kStopEvery);
  EXPECT_GE(r.max_travel, full.max_travel);
}

TEST(MinMaxAssignment, SolveNeverAllocates) {
  SplitMix64 rng(18);
  const Problem big = random_euclidean(5, 12, rng);
  const Problem small = random_asymmetric(3, 10, rng);
  std::vector<double> bad(16, 1.0);
  bad[5] = -1.0;
  MinMaxAssigner a;  // the only allocation
  AssignmentBudget limited;
  limited.max_work = 1000;
  MinMaxAssignment r1, r2, r3, r4;
  {
    HeapTripwire wire(HeapTripwire::Mode::kFail);
    r1 = a.solve(big.d, 5, 12);
    r2 = a.solve(small.d, 3, 10);
    r3 = a.solve(small.d, 3, 10, limited);
    r4 = a.solve(bad, 1, 3);
    EXPECT_EQ(wire.violations(), 0u);
  }
  EXPECT_TRUE(r1.proven_optimal);
  EXPECT_TRUE(r2.proven_optimal);
  EXPECT_FALSE(r3.proven_optimal);
  EXPECT_EQ(r4.status, AssignStatus::kBadDistance);
}

TEST(MinMaxAssignment, AgreesWithTheSeedsMilpSolvedByGlpsol) {
  if (!test::glpsol_available()) {
    GTEST_SKIP() << "glpsol not found (Debian package glpk-utils): the MILP (5)-(12) check needs it";
  }
  SplitMix64 rng(19);
  // (followers, waypoints): up to 3 followers and 7 waypoints, asymmetric and Euclidean.
  const std::pair<std::size_t, std::size_t> sizes[] = {{2, 4}, {2, 5}, {3, 5}, {2, 6}, {3, 6},
                                                       {2, 7}, {3, 7}, {1, 6}, {3, 2}, {2, 6}};
  int i = 0;
  for (const auto& [k, nw] : sizes) {
    const Problem p = (i++ % 2 == 0) ? random_euclidean(k, nw, rng) : random_asymmetric(k, nw, rng);
    const MinMaxAssignment r = assigner().solve(p.d, k, nw);
    ASSERT_TRUE(r.proven_optimal);
    const test::GlpsolOutcome milp = test::solve_with_glpsol(test::seed_milp_mathprog(p.d, k, nw), 60);
    ASSERT_TRUE(milp.objective.has_value()) << "k " << k << " nw " << nw << ": glpsol gave no optimum:\n"
                                            << milp.log;
    EXPECT_NEAR(*milp.objective, r.max_travel, 1e-6 * std::max(1.0, r.max_travel)) << "k " << k << " nw " << nw;
  }
}

}  // namespace
}  // namespace commap::planning
