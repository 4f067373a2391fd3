// Tests of the RM planner (seed 000, Algorithm 2): region sampling and spacing from other
// leaders' centres, the region of highest mean utility (checked against the pairs it scored),
// the greedy spaced waypoints (against a brute-force replay of the rule), safe destinations and
// backups with a guaranteed link, the min-max assignment wiring (against brute force), the stop
// function, determinism, bad input and no allocation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <vector>

#include "planning/environments.hpp"
#include "planning/rm_planner.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

using commap::test::HeapTripwire;

struct World {
  explicit World(OccupancyGrid g) : grid(std::move(g)), free_space(grid) {
    auto t = TravelTable::build(free_space);
    EXPECT_TRUE(t.ok());
    travel = std::move(t.value());
    pm = std::make_unique<PmPlanner>(grid, free_space, *travel);
    rm = std::make_unique<RmPlanner>(grid, free_space, *travel, *pm);
  }
  OccupancyGrid grid;
  FreeSpace free_space;
  std::unique_ptr<TravelTable> travel;
  std::unique_ptr<PmPlanner> pm;
  std::unique_ptr<RmPlanner> rm;
};

World& office() {
  static World w([] {
    auto env = load_environment("office");
    EXPECT_TRUE(env.ok()) << env.error().message;
    return env.value().grid;
  }());
  return w;
}

// Utility: a term of the pair's first place (the region's centre) plus one of its second (the
// point paired with it), so that regions and waypoints both have a clear order; records every
// pair and value when asked (the vectors are reserved by the test: plan() must not allocate).
struct Recorder {
  Vec2 hot{70.0, 25.0};  // utility grows towards it
  std::vector<PairCandidate>* seen = nullptr;
  std::vector<double>* values = nullptr;
};
void toward_hot(void* ctx, std::span<const PairCandidate> c, std::span<double> u) {
  auto* r = static_cast<Recorder*>(ctx);
  for (std::size_t i = 0; i < c.size(); ++i) {
    u[i] = 200.0 - TravelTable::straight(c[i].a, r->hot) - 0.5 * TravelTable::straight(c[i].b, r->hot);
    if (r->seen != nullptr) r->seen->push_back(c[i]);
    if (r->values != nullptr) r->values->push_back(u[i]);
  }
}

RmPlanInput input(std::span<const Vec2> followers, double range = 50.0, double d_min = 20.0, int waypoints = 4) {
  RmPlanInput in;
  in.leader = {10.5, 18.5};
  in.followers = followers;
  in.range_m = range;
  in.d_min_m = d_min;
  in.regions = 100;
  in.waypoints = waypoints;
  return in;
}

bool free_at(const World& w, Vec2 p) { return w.free_space.is_free(p); }

TEST(RmPlanner, ChoosesTheRegionOfHighestMeanAmongThoseItScored) {
  World& w = office();
  std::vector<PairCandidate> seen;
  std::vector<double> values;
  seen.reserve(20000);
  values.reserve(20000);
  Recorder rec;
  rec.seen = &seen;
  rec.values = &values;
  const std::vector<Vec2> followers{{12.5, 18.5}};
  SplitMix64 rng(7);
  const RmPlan plan = w.rm->plan(input(followers), rng, toward_hot, &rec);
  ASSERT_TRUE(plan.found()) << plan.error.c_str();
  // The region pairs come first: (centre, p) with p within R_c of the centre, free.
  const std::size_t region_pairs = static_cast<std::size_t>(plan.regions_scored) * RmPlanner::kRegionPoints -
                                   static_cast<std::size_t>(plan.failed_draws);
  ASSERT_LE(region_pairs, seen.size());
  EXPECT_EQ(plan.regions_scored, 100);
  std::map<std::pair<double, double>, std::pair<double, int>> mean;
  for (std::size_t i = 0; i < region_pairs; ++i) {
    EXPECT_LE(TravelTable::straight(seen[i].a, seen[i].b), 50.0);
    EXPECT_TRUE(free_at(w, seen[i].b));
    auto& m = mean[{seen[i].a.x, seen[i].a.y}];
    m.first += values[i];
    ++m.second;
  }
  EXPECT_EQ(mean.size(), 100u);
  double best = -1e300;
  Vec2 best_c{};
  for (const auto& [c, m] : mean) {
    if (m.first / m.second > best) {
      best = m.first / m.second;
      best_c = {c.first, c.second};
    }
  }
  EXPECT_EQ(plan.centre.x, best_c.x);
  EXPECT_EQ(plan.centre.y, best_c.y);
  EXPECT_NEAR(plan.score, best, 1e-9);
  EXPECT_TRUE(free_at(w, plan.centre));
  EXPECT_LT(TravelTable::straight(plan.centre, rec.hot), 30.0);  // the utility pulls it there
}

TEST(RmPlanner, CentresKeepDMinFromOtherLeadersCentres) {
  World& w = office();
  const std::vector<Vec2> followers{{12.5, 18.5}};
  // Without another leader the centre goes near the hot corner; with another leader's centre
  // there, it must stay d_min (travel) away from it.
  Recorder rec;
  const Vec2 other = rec.hot;
  ASSERT_TRUE(free_at(w, other));
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    SplitMix64 a(seed), b(seed);
    RmPlanInput in = input(followers, 50.0, 25.0, 2);
    const RmPlan alone = w.rm->plan(in, a, toward_hot, &rec);
    const std::vector<Vec2> others{other};
    in.other_centres = others;
    const RmPlan spaced = w.rm->plan(in, b, toward_hot, &rec);
    ASSERT_TRUE(alone.found() && spaced.found());
    EXPECT_LT(w.travel->distance(alone.centre, other), 25.0) << "seed " << seed;
    EXPECT_GE(w.travel->distance(spaced.centre, other), 25.0) << "seed " << seed;
    EXPECT_GT(spaced.regions_pruned, 0);
    EXPECT_EQ(alone.regions_pruned, 0);
    EXPECT_EQ(spaced.regions_sampled, 100);
  }
}

TEST(RmPlanner, WaypointsFollowTheGreedySpacedRule) {
  World& w = office();
  std::vector<PairCandidate> seen;
  std::vector<double> values;
  seen.reserve(20000);
  values.reserve(20000);
  Recorder rec;
  rec.seen = &seen;
  rec.values = &values;
  const std::vector<Vec2> followers{{12.5, 18.5}, {14.5, 18.5}};
  SplitMix64 rng(11);
  const double d_min = 15.0;
  const RmPlan plan = w.rm->plan(input(followers, 50.0, d_min, 6), rng, toward_hot, &rec);
  ASSERT_TRUE(plan.found()) << plan.error.c_str();
  // The grid's pairs are the last grid_points ones, each (centre, p).
  const std::size_t g = static_cast<std::size_t>(plan.grid_points);
  ASSERT_GE(seen.size(), g);
  const std::size_t first = seen.size() - g;
  std::vector<std::size_t> chosen;
  while (chosen.size() < 6) {
    std::size_t pick = g;
    for (std::size_t i = 0; i < g; ++i) {
      const PairCandidate& c = seen[first + i];
      EXPECT_EQ(c.a.x, plan.centre.x);
      bool ok = true;
      for (std::size_t j : chosen)
        if (i == j || w.travel->distance(c.b, seen[first + j].b) < d_min) ok = false;
      if (ok && (pick == g || values[first + i] > values[first + pick])) pick = i;
    }
    if (pick == g) break;
    chosen.push_back(pick);
  }
  ASSERT_EQ(plan.waypoints.size(), chosen.size());
  EXPECT_GE(plan.waypoints.size(), 3u);
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    EXPECT_EQ(plan.waypoints[k].x, seen[first + chosen[k]].b.x);
    EXPECT_EQ(plan.waypoints[k].y, seen[first + chosen[k]].b.y);
    EXPECT_LE(TravelTable::straight(plan.waypoints[k], plan.centre), 50.0);
    EXPECT_TRUE(free_at(w, plan.waypoints[k]));
    for (std::size_t j = 0; j < k; ++j) EXPECT_GE(w.travel->distance(plan.waypoints[k], plan.waypoints[j]), d_min);
  }
}

// Every waypoint is visited once: as a safe destination of phase one or on one path.
void expect_partition(const RmPlan& plan) {
  std::vector<int> visits(plan.waypoints.size(), 0);
  auto count = [&](Vec2 p) {
    for (std::size_t i = 0; i < plan.waypoints.size(); ++i)
      if (plan.waypoints[i] == p) {
        ++visits[i];
        return true;
      }
    return false;
  };
  for (std::size_t f = 0; f < plan.follower_count; ++f) {
    const RmFollowerPlan& p = plan.followers[f];
    EXPECT_EQ(count(p.safe), p.safe_is_waypoint);
    for (const Vec2 q : p.path) EXPECT_TRUE(count(q));
  }
  for (int v : visits) EXPECT_EQ(v, 1);
}

TEST(RmPlanner, SafeDestinationsAndBackupsHaveAGuaranteedLinkToTheCentre) {
  World& w = office();
  Recorder rec;
  const std::vector<Vec2> followers{{12.5, 18.5}, {14.5, 12.5}, {40.5, 18.5}};
  int safe_from_w = 0, safe_elsewhere = 0, backups_moved = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    for (double range : {20.0, 50.0}) {
      SplitMix64 rng(seed);
      const RmPlan plan = w.rm->plan(input(followers, range, 10.0, 6), rng, toward_hot, &rec);
      ASSERT_TRUE(plan.found()) << plan.error.c_str();
      ASSERT_EQ(plan.follower_count, 3u);
      expect_partition(plan);
      for (std::size_t f = 0; f < 3; ++f) {
        const RmFollowerPlan& p = plan.followers[f];
        EXPECT_TRUE(w.pm->link_guaranteed(plan.centre, p.safe, range));
        EXPECT_TRUE(w.pm->link_guaranteed(plan.centre, p.backup, range));
        EXPECT_TRUE(free_at(w, p.backup));
        const Vec2 end = p.path.empty() ? p.safe : p.path.back();
        if (w.pm->link_guaranteed(plan.centre, end, range)) EXPECT_EQ(p.backup, end);
        else ++backups_moved;
        (p.safe_is_waypoint ? safe_from_w : safe_elsewhere) += 1;
        EXPECT_NEAR(p.to_safe_m, w.travel->distance(followers[f], p.safe), 1e-9);
      }
    }
  }
  // Both phases of line 6 and both cases of line 8 happened.
  EXPECT_GT(safe_from_w, 0);
  EXPECT_GT(safe_elsewhere, 0);
  EXPECT_GT(backups_moved, 0);
}

TEST(RmPlanner, PhaseOneTakesTheClosestSafeWaypoint) {
  World& w = office();
  Recorder rec;
  const std::vector<Vec2> followers{{12.5, 18.5}};
  SplitMix64 rng(3);
  const RmPlan plan = w.rm->plan(input(followers, 50.0, 10.0, 6), rng, toward_hot, &rec);
  ASSERT_TRUE(plan.found());
  double best = std::numeric_limits<double>::infinity();
  Vec2 want{};
  for (const Vec2 p : plan.waypoints) {
    if (!w.pm->link_guaranteed(plan.centre, p, 50.0)) continue;
    const double d = w.travel->distance(followers[0], p);
    if (d < best) {
      best = d;
      want = p;
    }
  }
  ASSERT_LT(best, std::numeric_limits<double>::infinity()) << "no safe waypoint: change the seed";
  EXPECT_TRUE(plan.followers[0].safe_is_waypoint);
  EXPECT_EQ(plan.followers[0].safe, want);
}

// The best longest open path over every assignment and order of the remaining waypoints.
double brute_force_minmax(const TravelTable& t, std::span<const Vec2> starts, std::span<const Vec2> pts) {
  const std::size_t k = starts.size(), m = pts.size();
  double best = std::numeric_limits<double>::infinity();
  std::vector<std::size_t> owner(m, 0);
  for (;;) {
    double worst = 0.0;
    for (std::size_t f = 0; f < k; ++f) {
      std::vector<std::size_t> mine;
      for (std::size_t i = 0; i < m; ++i)
        if (owner[i] == f) mine.push_back(i);
      double shortest = mine.empty() ? 0.0 : std::numeric_limits<double>::infinity();
      std::sort(mine.begin(), mine.end());
      if (!mine.empty()) {
        do {
          double len = t.distance(starts[f], pts[mine[0]]);
          for (std::size_t i = 1; i < mine.size(); ++i) len += t.distance(pts[mine[i - 1]], pts[mine[i]]);
          shortest = std::min(shortest, len);
        } while (std::next_permutation(mine.begin(), mine.end()));
      }
      worst = std::max(worst, shortest);
    }
    best = std::min(best, worst);
    std::size_t i = 0;
    while (i < m && ++owner[i] == k) owner[i++] = 0;
    if (i == m) break;
  }
  return best;
}

TEST(RmPlanner, RemainingWaypointsAreAssignedMinMaxOptimally) {
  World& w = office();
  Recorder rec;
  const std::vector<Vec2> followers{{12.5, 18.5}, {60.5, 10.5}};
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SplitMix64 rng(seed);
    const RmPlan plan = w.rm->plan(input(followers, 50.0, 8.0, 7), rng, toward_hot, &rec);
    ASSERT_TRUE(plan.found()) << plan.error.c_str();
    EXPECT_TRUE(plan.assignment_optimal);
    expect_partition(plan);
    std::vector<Vec2> starts, rest;
    for (std::size_t f = 0; f < 2; ++f) starts.push_back(plan.followers[f].safe);
    for (const Vec2 p : plan.waypoints) {
      bool is_safe = false;
      for (std::size_t f = 0; f < 2; ++f) is_safe |= plan.followers[f].safe_is_waypoint && plan.followers[f].safe == p;
      if (!is_safe) rest.push_back(p);
    }
    double longest = 0.0;
    for (std::size_t f = 0; f < 2; ++f) {
      const RmFollowerPlan& p = plan.followers[f];
      double len = 0.0;
      Vec2 at = p.safe;
      for (const Vec2 q : p.path) {
        len += w.travel->distance(at, q);
        at = q;
      }
      EXPECT_NEAR(len, p.path_m, 1e-6);
      longest = std::max(longest, len);
    }
    EXPECT_NEAR(longest, brute_force_minmax(*w.travel, starts, rest), 1e-6) << "seed " << seed;
    if (rest.size() >= 4) ++checked;
  }
  EXPECT_GT(checked, 0);  // some instance had a real choice to make
}

TEST(RmPlanner, SameSeedSamePlanOtherSeedOtherPlan) {
  World& w = office();
  Recorder rec;
  const std::vector<Vec2> followers{{12.5, 18.5}, {14.5, 18.5}};
  SplitMix64 a(99), b(99), c(100);
  const RmPlan p = w.rm->plan(input(followers), a, toward_hot, &rec);
  const RmPlan q = w.rm->plan(input(followers), b, toward_hot, &rec);
  const RmPlan r = w.rm->plan(input(followers), c, toward_hot, &rec);
  ASSERT_TRUE(p.found() && q.found() && r.found());
  EXPECT_EQ(p.centre, q.centre);
  ASSERT_EQ(p.waypoints.size(), q.waypoints.size());
  for (std::size_t i = 0; i < p.waypoints.size(); ++i) EXPECT_EQ(p.waypoints[i], q.waypoints[i]);
  for (std::size_t f = 0; f < 2; ++f) {
    EXPECT_EQ(p.followers[f].safe, q.followers[f].safe);
    EXPECT_EQ(p.followers[f].backup, q.followers[f].backup);
    ASSERT_EQ(p.followers[f].path.size(), q.followers[f].path.size());
  }
  EXPECT_FALSE(p.centre == r.centre);
}

bool stop_now(void*) { return true; }

TEST(RmPlanner, StopEndsTheRegionSearchWithTheBestSoFar) {
  World& w = office();
  Recorder rec;
  const std::vector<Vec2> followers{{12.5, 18.5}};
  SplitMix64 rng(5);
  const RmPlan plan = w.rm->plan(input(followers), rng, toward_hot, &rec, stop_now, nullptr);
  ASSERT_TRUE(plan.found());
  EXPECT_TRUE(plan.stopped);
  EXPECT_GT(plan.regions_scored, 0);
  EXPECT_LT(plan.regions_scored, 100);
  EXPECT_GE(plan.waypoints.size(), 1u);
}

TEST(RmPlanner, BadInputIsNamed) {
  World& w = office();
  Recorder rec;
  const std::vector<Vec2> one{{12.5, 18.5}};
  const std::vector<Vec2> six(6, Vec2{12.5, 18.5});
  const std::vector<Vec2> nan{{std::nan(""), 1.0}};
  auto error_of = [&](RmPlanInput in, UtilityFn u = toward_hot) {
    SplitMix64 rng(1);
    const RmPlan p = w.rm->plan(in, rng, u, &rec);
    EXPECT_FALSE(p.found());
    return std::string(p.error.view());
  };
  EXPECT_EQ(error_of(input(one), nullptr), "utility: null");
  EXPECT_EQ(error_of(input({})).rfind("followers", 0), 0u);
  EXPECT_EQ(error_of(input(six)).rfind("followers", 0), 0u);
  EXPECT_EQ(error_of(input(nan)).rfind("followers", 0), 0u);
  EXPECT_EQ(error_of(input(one, 0.0)).rfind("range_m", 0), 0u);
  EXPECT_EQ(error_of(input(one, 50.0, -1.0)).rfind("d_min_m", 0), 0u);
  EXPECT_EQ(error_of(input(one, 50.0, 20.0, 0)).rfind("waypoints", 0), 0u);
  EXPECT_EQ(error_of(input(one, 50.0, 20.0, 13)).rfind("waypoints", 0), 0u);
  RmPlanInput in = input(one);
  in.regions = 0;
  EXPECT_EQ(error_of(in).rfind("regions", 0), 0u);
  in = input(one);
  in.leader = {-100.0, -100.0};
  EXPECT_EQ(error_of(in).rfind("leader", 0), 0u);
  // Every candidate within d_min of another centre: no region, said so.
  in = input(one, 50.0, 1000.0);
  const std::vector<Vec2> others{{40.5, 18.5}};
  in.other_centres = others;
  SplitMix64 rng(1);
  const RmPlan p = w.rm->plan(in, rng, toward_hot, &rec);
  EXPECT_EQ(p.status, RmStatus::kNoRegion);
  EXPECT_EQ(p.regions_pruned, 100);
}

TEST(RmPlanner, PlanDoesNotAllocate) {
  World& w = office();
  Recorder rec;
  const std::vector<Vec2> followers{{12.5, 18.5}, {14.5, 18.5}, {16.5, 18.5}, {18.5, 18.5}, {20.5, 18.5}};
  const std::vector<Vec2> others{{60.5, 15.5}};
  RmPlanInput in = input(followers, 50.0, 5.0, 12);
  in.other_centres = others;
  SplitMix64 rng(2);
  (void)w.rm->plan(in, rng, toward_hot, &rec);  // warm up
  HeapTripwire wire(HeapTripwire::Mode::kFail);
  const RmPlan plan = w.rm->plan(in, rng, toward_hot, &rec);
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_TRUE(plan.found()) << plan.error.c_str();
  EXPECT_EQ(plan.waypoints.size(), 12u);
}

// A refused plan says why without allocating either: its message is a FixedError.
TEST(RmPlanner, ARefusedPlanNamesItsInputWithoutAllocating) {
  World& w = office();
  Recorder rec;
  const std::vector<Vec2> followers{{12.5, 18.5}};
  RmPlanInput in = input(followers);
  in.regions = 0;
  SplitMix64 rng(3);
  HeapTripwire wire(HeapTripwire::Mode::kFail);
  const RmPlan plan = w.rm->plan(in, rng, toward_hot, &rec);
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_EQ(plan.status, RmStatus::kBadInput);
  EXPECT_EQ(plan.error.view(), "regions: must be 1..1000");
}

}  // namespace
}  // namespace commap::planning
