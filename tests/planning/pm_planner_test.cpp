// Tests of the PM planner: joint waypoints, candidates (range, free space, component, walls),
// pruning against a brute-force check of its definition, the max-utility choice, min-max
// assignment, backups' guarantee, the stop function, determinism, no allocation, RAND.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include "planning/environments.hpp"
#include "planning/pm_planner.hpp"
#include "planning/wall_count.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::planning {
namespace {

using commap::test::HeapTripwire;

OccupancyGrid walled_room(int w, int h) {
  OccupancyGrid g(w, h, 0.1, {0.0, 0.0}, Cell::kFree);
  for (int c = 0; c < w; ++c) {
    g.set({c, 0}, Cell::kOccupied);
    g.set({c, h - 1}, Cell::kOccupied);
  }
  for (int r = 0; r < h; ++r) {
    g.set({0, r}, Cell::kOccupied);
    g.set({w - 1, r}, Cell::kOccupied);
  }
  return g;
}

// A 30 m x 20 m hall split by a wall at x = 15 m with a 1.5 m door, and a closed-off 2 m room in
// the top-left corner (a second component the candidates must avoid).
OccupancyGrid small_world() {
  OccupancyGrid g = walled_room(300, 200);
  for (int r = 0; r < 200; ++r)
    if (r < 90 || r > 105) g.set({150, r}, Cell::kOccupied);
  for (int i = 0; i < 20; ++i) {
    g.set({20, 180 + i}, Cell::kOccupied);
    g.set({i, 180}, Cell::kOccupied);
  }
  return g;
}

struct World {
  explicit World(OccupancyGrid g) : grid(std::move(g)), free_space(grid) {
    auto t = TravelTable::build(free_space);
    EXPECT_TRUE(t.ok());
    travel = std::move(t.value());
    planner = std::make_unique<PmPlanner>(grid, free_space, *travel);
  }
  OccupancyGrid grid;
  FreeSpace free_space;
  std::unique_ptr<TravelTable> travel;
  std::unique_ptr<PmPlanner> planner;
};

World& small() {
  static World w(small_world());
  return w;
}
World& office() {
  static World w([] {
    auto env = load_environment("office");
    EXPECT_TRUE(env.ok()) << env.error().message;
    return env.value().grid;
  }());
  return w;
}

// Utility: the sum of both ends' distances from a point (so the farthest pairs win), recording
// what it was asked about when `seen` is set (reserved by the test: no allocation in plan()).
struct FarFrom {
  Vec2 point;
  std::vector<PairCandidate>* seen = nullptr;
  std::vector<double>* values = nullptr;
  int calls = 0;
};
void far_from(void* ctx, std::span<const PairCandidate> c, std::span<double> u) {
  auto* f = static_cast<FarFrom*>(ctx);
  ++f->calls;
  for (std::size_t i = 0; i < c.size(); ++i) {
    u[i] = TravelTable::straight(c[i].a, f->point) + TravelTable::straight(c[i].b, f->point);
    if (f->seen != nullptr) f->seen->push_back(c[i]);
    if (f->values != nullptr) f->values->push_back(u[i]);
  }
}

struct Observed {
  std::vector<PairCandidate> drawn;
  std::vector<bool> pruned;
};
void observe(void* ctx, const PairCandidate& c, bool pruned) {
  auto* o = static_cast<Observed*>(ctx);
  o->drawn.push_back(c);
  o->pruned.push_back(pruned);
}

// The pruning rule written from its definition (planning/pm_planner.hpp).
bool close_brute_force(const TravelTable& t, const PairCandidate& c, std::span<const JointWaypoint> joint, double d_min) {
  for (const JointWaypoint& j : joint) {
    const bool straight = t.distance(c.a, j.leader) < d_min && t.distance(c.b, j.follower) < d_min;
    const bool crossed = t.distance(c.a, j.follower) < d_min && t.distance(c.b, j.leader) < d_min;
    if (straight || crossed) return true;
  }
  return false;
}

bool same_pair(Vec2 a, Vec2 b, Vec2 p, Vec2 q) { return (a == p && b == q) || (a == q && b == p); }

std::vector<JointWaypoint> random_joint(const FreeSpace& fs, std::size_t n, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<JointWaypoint> j;
  for (std::size_t i = 0; i < n; ++i) j.push_back({*fs.sample(rng, 0), *fs.sample(rng, 0)});
  return j;
}

// Everything the plan promises about its candidates, checked on one world.
void check_plan(World& w, Vec2 leader, Vec2 follower, double range, double d_min, std::uint64_t seed) {
  const auto joint = random_joint(w.free_space, 40, seed + 100);
  Observed obs;
  obs.drawn.reserve(PmPlanner::kMaxCandidates);
  std::vector<PairCandidate> seen;
  std::vector<double> values;
  seen.reserve(PmPlanner::kMaxCandidates);
  values.reserve(PmPlanner::kMaxCandidates);
  FarFrom util{{2.0, 2.0}, &seen, &values};
  w.planner->set_observer(observe, &obs);
  PmPlanInput in{leader, follower, joint, range, d_min, 3000};
  SplitMix64 rng(seed);
  const PmPlan plan = w.planner->plan(in, rng, far_from, &util);
  w.planner->set_observer(nullptr, nullptr);
  ASSERT_TRUE(plan.found);

  const int component = w.free_space.component(leader);
  ASSERT_GE(component, 0);
  EXPECT_EQ(plan.sampled + plan.failed_draws, 3000);
  EXPECT_EQ(static_cast<std::size_t>(plan.sampled), obs.drawn.size());
  int pruned = 0;
  std::vector<PairCandidate> survivors;
  for (std::size_t i = 0; i < obs.drawn.size(); ++i) {
    const PairCandidate& c = obs.drawn[i];
    ASSERT_LE(TravelTable::straight(c.a, c.b), range);
    ASSERT_EQ(w.free_space.component(c.a), component);
    ASSERT_EQ(w.free_space.component(c.b), component);
    ASSERT_EQ(obs.pruned[i], close_brute_force(*w.travel, c, joint, d_min)) << "candidate " << i;
    if (obs.pruned[i]) {
      ++pruned;
    } else {
      ASSERT_EQ(c.walls, grid_wall_count(w.grid, c.a, c.b));
      survivors.push_back(c);
    }
  }
  EXPECT_EQ(plan.pruned, pruned);
  EXPECT_GT(pruned, 0);
  EXPECT_GT(plan.scored, 0);
  EXPECT_EQ(plan.scored, plan.sampled - plan.pruned);
  // The utility saw exactly the survivors, in order, and the plan took the best of them.
  ASSERT_EQ(seen.size(), survivors.size());
  for (std::size_t i = 0; i < seen.size(); ++i) {
    ASSERT_TRUE(seen[i].a == survivors[i].a && seen[i].b == survivors[i].b && seen[i].walls == survivors[i].walls);
  }
  const auto best = std::max_element(values.begin(), values.end()) - values.begin();
  EXPECT_EQ(plan.utility, values[static_cast<std::size_t>(best)]);
  EXPECT_TRUE(same_pair(plan.leader_target, plan.follower_target, seen[static_cast<std::size_t>(best)].a,
                        seen[static_cast<std::size_t>(best)].b));

  // Min-max assignment.
  const TravelTable& t = *w.travel;
  EXPECT_EQ(plan.leader_travel_m, t.distance(leader, plan.leader_target));
  EXPECT_EQ(plan.follower_travel_m, t.distance(follower, plan.follower_target));
  const double swapped = std::max(t.distance(leader, plan.follower_target), t.distance(follower, plan.leader_target));
  EXPECT_LE(std::max(plan.leader_travel_m, plan.follower_travel_m), swapped);

  // Backups.
  EXPECT_TRUE(w.planner->link_guaranteed(plan.leader_backup, plan.follower_backup, range));
  EXPECT_EQ(w.free_space.component(plan.leader_backup), component);
  EXPECT_EQ(w.free_space.component(plan.follower_backup), component);
}

TEST(ExtrapolateJoint, ConstantSpeedShorterPathWaits) {
  const Vec2 lp[] = {{0, 0}, {4, 0}, {4, 0}, {10, 0}};  // 10 m, with a repeated point
  const Vec2 fp[] = {{0, 5}, {4, 5}};                    // 4 m
  JointWaypoint out[32];
  const std::size_t n = extrapolate_joint(lp, fp, 1.0, out);
  ASSERT_EQ(n, 11u);  // at 0, 1, ..., 9 m and both ends
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_NEAR(out[k].leader.x, static_cast<double>(k), 1e-12);
    EXPECT_EQ(out[k].leader.y, 0.0);
    EXPECT_NEAR(out[k].follower.x, std::min(4.0, static_cast<double>(k)), 1e-12);
    EXPECT_EQ(out[k].follower.y, 5.0);
  }
  EXPECT_EQ(out[10].leader, (Vec2{10, 0}));
  EXPECT_EQ(out[10].follower, (Vec2{4, 5}));
}

TEST(ExtrapolateJoint, WidensTheStepToFitAndKeepsTheEnds) {
  const Vec2 lp[] = {{0, 0}, {10, 0}};
  const Vec2 fp[] = {{0, 1}, {0, 11}};
  JointWaypoint out[5];
  ASSERT_EQ(extrapolate_joint(lp, fp, 0.1, out), 5u);  // 101 positions would not fit: every 2.5 m
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(out[k].leader.x, 2.5 * static_cast<double>(k), 1e-12);
    EXPECT_NEAR(out[k].follower.y, 1.0 + 2.5 * static_cast<double>(k), 1e-12);
  }
  JointWaypoint one[1];
  ASSERT_EQ(extrapolate_joint(lp, fp, 1.0, one), 1u);
  EXPECT_EQ(one[0].leader, (Vec2{10, 0}));
  EXPECT_EQ(one[0].follower, (Vec2{0, 11}));
}

TEST(ExtrapolateJoint, BadInputGivesNothing) {
  const Vec2 lp[] = {{0, 0}, {10, 0}};
  const Vec2 bad[] = {{0, 0}, {std::nan(""), 1.0}};
  const Vec2 still[] = {{3, 3}};
  JointWaypoint out[8];
  EXPECT_EQ(extrapolate_joint({}, lp, 1.0, out), 0u);
  EXPECT_EQ(extrapolate_joint(lp, bad, 1.0, out), 0u);
  EXPECT_EQ(extrapolate_joint(lp, lp, 0.0, out), 0u);
  EXPECT_EQ(extrapolate_joint(lp, lp, -1.0, out), 0u);
  EXPECT_EQ(extrapolate_joint(lp, lp, std::numeric_limits<double>::infinity(), out), 0u);
  EXPECT_EQ(extrapolate_joint(lp, lp, 1.0, std::span<JointWaypoint>()), 0u);
  // Both standing still: one position.
  ASSERT_EQ(extrapolate_joint(still, still, 1.0, out), 1u);
  EXPECT_EQ(out[0].leader, (Vec2{3, 3}));
}

TEST(PmPlanner, SmallWorldCandidatesPruningChoiceAssignmentBackups) {
  check_plan(small(), {3.0, 3.0}, {5.0, 4.0}, 12.0, 6.0, 1);
}

TEST(PmPlanner, OfficeCandidatesPruningChoiceAssignmentBackups) {
  World& w = office();
  SplitMix64 rng(9);
  const Vec2 leader = *w.free_space.sample(rng, 0), follower = *w.free_space.sample(rng, 0);
  check_plan(w, leader, follower, 50.0, 8.0, 2);
}

// Utility: the closer a is to p and b to q, the better.
struct TwoPoints {
  Vec2 p, q;
};
void near_two(void* ctx, std::span<const PairCandidate> c, std::span<double> u) {
  const auto* t = static_cast<const TwoPoints*>(ctx);
  for (std::size_t i = 0; i < c.size(); ++i) u[i] = -(TravelTable::straight(c[i].a, t->p) + TravelTable::straight(c[i].b, t->q));
}

TEST(PmPlanner, MinMaxAssignmentSwapsWhenBetter) {
  // The chosen pair is near (28, 16) and (28, 6); a robot standing near each end gets that end,
  // whichever of them is the leader.
  World& w = small();
  TwoPoints util{{28.0, 16.0}, {28.0, 6.0}};
  for (const bool swap : {false, true}) {
    PmPlanInput in{{25.0, 5.0}, {25.0, 15.0}, {}, 12.0, 0.0, 4000};
    if (swap) std::swap(in.leader, in.follower);
    SplitMix64 rng(4);
    const PmPlan plan = w.planner->plan(in, rng, near_two, &util);
    ASSERT_TRUE(plan.found);
    EXPECT_EQ(plan.pruned, 0);
    const TravelTable& t = *w.travel;
    const double chosen = std::max(plan.leader_travel_m, plan.follower_travel_m);
    const double other = std::max(t.distance(in.leader, plan.follower_target), t.distance(in.follower, plan.leader_target));
    EXPECT_LE(chosen, other);
    // The leader stands 3.2 m from the end it should get, 10.4 m from the other.
    const Vec2 near_leader = swap ? util.p : util.q, near_follower = swap ? util.q : util.p;
    EXPECT_LT(TravelTable::straight(plan.leader_target, near_leader), 2.0) << swap;
    EXPECT_LT(TravelTable::straight(plan.follower_target, near_follower), 2.0) << swap;
  }
}

TEST(PmPlanner, BackupsAreTheTargetsWhenTheirLinkIsGuaranteed) {
  World& w = small();
  SplitMix64 rng(3);
  Vec2 bl, bf;
  w.planner->backups({3.0, 3.0}, {6.9, 3.0}, 12.0, rng, bl, bf);  // 3.9 m <= 12 / 3
  EXPECT_EQ(bl, (Vec2{3.0, 3.0}));
  EXPECT_EQ(bf, (Vec2{6.9, 3.0}));
  w.planner->backups({3.0, 3.0}, {8.5, 3.0}, 12.0, rng, bl, bf);  // 5.5 m <= 6 in sight
  EXPECT_EQ(bl, (Vec2{3.0, 3.0}));
  EXPECT_EQ(bf, (Vec2{8.5, 3.0}));
  // 5.5 m through the wall at x = 15 m: not guaranteed, so they move.
  w.planner->backups({12.5, 3.0}, {18.0, 3.0}, 12.0, rng, bl, bf);
  EXPECT_FALSE(bl == (Vec2{12.5, 3.0}) && bf == (Vec2{18.0, 3.0}));
  EXPECT_TRUE(w.planner->link_guaranteed(bl, bf, 12.0));
}

TEST(PmPlanner, BackupsInTheOpenMeetHalfway) {
  // A 46 m x 10 m hall, targets 40 m apart, range 30: in sight everywhere, so the best backups
  // are 15 m apart, each 12.5 m from its target.
  World w(walled_room(460, 100));
  SplitMix64 rng(5);
  Vec2 bl, bf;
  const Vec2 tl{3.0, 5.0}, tf{43.0, 5.0};
  w.planner->backups(tl, tf, 30.0, rng, bl, bf);
  ASSERT_TRUE(w.planner->link_guaranteed(bl, bf, 30.0));
  const double cost = std::max(w.travel->distance(tl, bl), w.travel->distance(tf, bf));
  EXPECT_LE(cost, 12.5 + 1.5);  // table error and the sampled candidates
  EXPECT_GE(cost, 12.5 - 1.0);
}

TEST(PmPlanner, BackupsAcrossAWallGoThroughTheDoor) {
  World& w = small();
  SplitMix64 rng(6);
  Vec2 bl, bf;
  const Vec2 tl{5.0, 3.0}, tf{25.0, 3.0};  // 20 m apart across the wall; the door is at y 9..10.5
  w.planner->backups(tl, tf, 12.0, rng, bl, bf);
  ASSERT_TRUE(w.planner->link_guaranteed(bl, bf, 12.0));
  EXPECT_TRUE(w.free_space.is_free(bl) && w.free_space.is_free(bf));
  const double cost = std::max(w.travel->distance(tl, bl), w.travel->distance(tf, bf));
  // No worse than meeting at either target.
  EXPECT_LE(cost, w.travel->distance(tl, tf));
}

// backups() against the exhaustive answer over a 0.5 m lattice of free places: never more than
// half a metre worse (it samples; measured: within 0.21 m), on targets through the wall, around the closed room and
// in the open.
TEST(PmPlanner, BackupsAreNearTheExhaustiveBestPair) {
  World& w = small();
  std::vector<Vec2> lattice;
  for (double y = 0.25; y < 20.0; y += 0.5)
    for (double x = 0.25; x < 30.0; x += 0.5)
      if (w.free_space.component(Vec2{x, y}) == 0) lattice.push_back({x, y});
  const double range = 12.0;
  const Vec2 cases[][2] = {{{5.0, 3.0}, {25.0, 3.0}}, {{3.0, 15.0}, {14.0, 3.0}}, {{17.0, 17.0}, {29.0, 2.0}},
                           {{2.0, 2.0}, {28.0, 18.0}}};
  SplitMix64 rng(12);
  for (const auto& c : cases) {
    const Vec2 tl = c[0], tf = c[1];
    std::vector<double> dl, df;
    for (const Vec2 p : lattice) {
      dl.push_back(w.travel->distance(tl, p));
      df.push_back(w.travel->distance(tf, p));
    }
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < lattice.size(); ++i) {
      if (dl[i] >= best) continue;
      for (std::size_t j = 0; j < lattice.size(); ++j) {
        const double cost = std::max(dl[i], df[j]);
        if (cost < best && w.planner->link_guaranteed(lattice[i], lattice[j], range)) best = cost;
      }
    }
    Vec2 bl, bf;
    w.planner->backups(tl, tf, range, rng, bl, bf);
    ASSERT_TRUE(w.planner->link_guaranteed(bl, bf, range));
    const double cost = std::max(w.travel->distance(tl, bl), w.travel->distance(tf, bf));
    EXPECT_LE(cost, best + 0.5) << tl.x << "," << tl.y << " -> " << tf.x << "," << tf.y;
    std::printf("backups %.1f,%.1f / %.1f,%.1f: larger move %.2f m, exhaustive over the lattice %.2f m\n", tl.x, tl.y,
                tf.x, tf.y, cost, best);
  }
}

int g_stop_calls = 0;
bool stop_at_first(void*) { return ++g_stop_calls >= 1; }
bool never_stop(void*) {
  ++g_stop_calls;
  return false;
}

TEST(PmPlanner, StopFunctionIsAskedBetweenBatchesAndHonoured) {
  World& w = small();
  FarFrom util{{2.0, 2.0}};
  PmPlanInput in{{3.0, 3.0}, {5.0, 4.0}, {}, 12.0, 6.0, 2300};
  SplitMix64 rng(7);
  g_stop_calls = 0;
  PmPlan plan = w.planner->plan(in, rng, far_from, &util, stop_at_first, nullptr);
  ASSERT_TRUE(plan.found);
  EXPECT_EQ(g_stop_calls, 1);
  EXPECT_EQ(plan.scored, static_cast<int>(PmPlanner::kBatch));
  EXPECT_EQ(util.calls, 1);
  g_stop_calls = 0;
  util.calls = 0;
  SplitMix64 rng2(7);
  plan = w.planner->plan(in, rng2, far_from, &util, never_stop, nullptr);
  EXPECT_EQ(plan.scored + plan.pruned, plan.sampled);
  EXPECT_EQ(plan.sampled + plan.failed_draws, 2300);
  EXPECT_EQ(util.calls, 5);    // 4 full batches and the rest
  EXPECT_EQ(g_stop_calls, 4);  // after each full batch, none after the last
}

bool same_plan(const PmPlan& a, const PmPlan& b) {
  return a.found == b.found && a.leader_target == b.leader_target && a.follower_target == b.follower_target &&
         a.leader_backup == b.leader_backup && a.follower_backup == b.follower_backup && a.utility == b.utility &&
         a.leader_travel_m == b.leader_travel_m && a.follower_travel_m == b.follower_travel_m && a.sampled == b.sampled &&
         a.pruned == b.pruned && a.scored == b.scored && a.failed_draws == b.failed_draws;
}

TEST(PmPlanner, SameSeedSamePlan) {
  World& w = office();
  const auto joint = random_joint(w.free_space, 40, 77);
  FarFrom util{{40.0, 15.0}};
  PmPlanInput in{{10.0, 10.0}, {12.0, 10.0}, joint, 50.0, 20.0, 10000};
  ASSERT_TRUE(w.free_space.is_free(in.leader) && w.free_space.is_free(in.follower));
  PmPlanner other(w.grid, w.free_space, *w.travel);
  SplitMix64 r1(123), r2(123), r3(124);
  const PmPlan a = w.planner->plan(in, r1, far_from, &util);
  const PmPlan b = other.plan(in, r2, far_from, &util);
  const PmPlan c = w.planner->plan(in, r3, far_from, &util);
  ASSERT_TRUE(a.found);
  EXPECT_TRUE(same_plan(a, b));
  EXPECT_EQ(r1.state(), r2.state());
  EXPECT_FALSE(same_plan(a, c));
}

TEST(PmPlanner, PlanBackupsRandomAndJointNeverAllocate) {
  World& w = office();
  const auto joint = random_joint(w.free_space, 40, 78);
  FarFrom util{{40.0, 15.0}};
  PmPlanInput in{{10.0, 10.0}, {12.0, 10.0}, joint, 50.0, 20.0, 10000};
  const Vec2 lp[] = {{10.0, 10.0}, {40.0, 10.0}, {40.0, 20.0}};
  const Vec2 fp[] = {{12.0, 10.0}, {60.0, 10.0}};
  JointWaypoint out[64];
  SplitMix64 rng(5);
  Vec2 bl, bf, dest;
  HeapTripwire wire(HeapTripwire::Mode::kFail);
  const PmPlan plan = w.planner->plan(in, rng, far_from, &util);
  w.planner->backups({5.0, 5.0}, {70.0, 25.0}, 50.0, rng, bl, bf);
  const bool drawn = random_destination(w.free_space, in.leader, rng, dest);
  const std::size_t n = extrapolate_joint(lp, fp, 1.0, out);
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_TRUE(plan.found);
  EXPECT_TRUE(drawn);
  EXPECT_EQ(n, 49u);  // every metre of the longer path's 48 m, and the ends
}

TEST(PmPlanner, NothingToPlanFrom) {
  World& w = small();
  FarFrom util{{2.0, 2.0}};
  SplitMix64 rng(1);
  PmPlanInput in{{3.0, 3.0}, {5.0, 4.0}, {}, 12.0, 6.0, 100};
  EXPECT_FALSE(w.planner->plan(in, rng, nullptr, nullptr).found);
  PmPlanInput zero_range = in;
  zero_range.range_m = 0.0;
  EXPECT_FALSE(w.planner->plan(zero_range, rng, far_from, &util).found);
  PmPlanInput nan_range = in;
  nan_range.range_m = std::nan("");
  EXPECT_FALSE(w.planner->plan(nan_range, rng, far_from, &util).found);
  PmPlanInput off_map = in;
  off_map.leader = {-50.0, -50.0};
  off_map.follower = {std::nan(""), 1.0};
  EXPECT_FALSE(w.planner->plan(off_map, rng, far_from, &util).found);
  PmPlanInput none = in;
  none.candidates = 0;
  const PmPlan p = w.planner->plan(none, rng, far_from, &util);
  EXPECT_FALSE(p.found);
  EXPECT_EQ(p.sampled, 0);
}

TEST(PmPlanner, RobotsJustInsideAnInflatedWallStillPlan) {
  World& w = small();
  FarFrom util{{2.0, 2.0}};
  SplitMix64 rng(2);
  PmPlanInput in{{0.15, 3.0}, {5.0, 4.0}, {}, 12.0, 6.0, 500};  // 0.15 m from the outer wall
  ASSERT_FALSE(w.free_space.is_free(in.leader));
  const PmPlan p = w.planner->plan(in, rng, far_from, &util);
  ASSERT_TRUE(p.found);
  EXPECT_TRUE(std::isfinite(p.leader_travel_m));
}

TEST(RandomDestination, StaysInTheComponentOfFrom) {
  World& w = small();
  SplitMix64 rng(3);
  const Vec2 in_corner{1.0, 19.0};  // the closed-off room
  ASSERT_TRUE(w.free_space.is_free(in_corner));
  const int corner = w.free_space.component(in_corner);
  ASSERT_NE(corner, w.free_space.component(Vec2{10.0, 10.0}));
  for (int i = 0; i < 200; ++i) {
    Vec2 d;
    ASSERT_TRUE(random_destination(w.free_space, in_corner, rng, d));
    ASSERT_EQ(w.free_space.component(d), corner);
    ASSERT_TRUE(random_destination(w.free_space, Vec2{10.0, 10.0}, rng, d));
    ASSERT_EQ(w.free_space.component(d), 0);
    ASSERT_TRUE(random_destination(w.free_space, Vec2{-100.0, 3.0}, rng, d));  // off the map: anywhere
    ASSERT_TRUE(w.free_space.is_free(d));
  }
  const OccupancyGrid walls(20, 20, 0.1, {0.0, 0.0}, Cell::kOccupied);
  const FreeSpace none(walls);
  Vec2 d;
  EXPECT_FALSE(random_destination(none, {1.0, 1.0}, rng, d));
}

}  // namespace
}  // namespace commap::planning
