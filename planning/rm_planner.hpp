// The Region Mapping planner of the seed (000, Algorithm 2), for one leader and its followers:
// n_s^RM candidate circular regions (diameter 2 R_c) whose centres are at least d_min (travel
// distance) from the centres other leaders are mapping; the region with the highest mean
// predictive variance; n_w waypoints chosen greedily on a fine grid of the region; the
// followers' initial safe destinations; the remaining waypoints assigned as open paths minimising
// the longest follower's travel (MinMaxAssigner, the exact solver of the seed's MILP (5)-(12));
// a backup per follower with a guaranteed link to the centre. The GP's variance comes from the
// caller (UtilityFn, as for PM: planning/ does not know the GP). Fixed memory after
// construction; bounded (StopFn between region batches, the assignment's work budget).
//
// Precisely (the seed leaves these open; see planning/README.md, "RM planner"):
// - A region's score is the mean utility of kRegionPoints pairs (centre, p), p drawn uniformly
//   in the region's free space in the leader's component: the leader stands at the centre while
//   its followers measure, so those are the pairs the group can take.
// - Waypoints come from a square grid over the region (spacing so that at most kMaxGrid points
//   fall in the disc, never finer than the map); each scored as the pair (centre, p). Greedy:
//   the best-scoring point at least d_min (travel distance) from every waypoint chosen so far,
//   until n_w or none is left.
// - Safe destinations: repeatedly the (follower, waypoint) pair with the shortest travel among
//   unassigned followers and waypoints whose link to the centre is guaranteed
//   (PmPlanner::link_guaranteed: within R_c / 3, or R_c / 2 with line of sight); that waypoint
//   leaves W. A follower still without one gets the grid point with a guaranteed link nearest
//   it in travel (the centre itself when there is none).
// - Backups: the follower's last waypoint when its link to the centre is guaranteed, else the
//   grid point with a guaranteed link nearest it in travel (the leader stays at the centre, so
//   "the pair closest to the targets" of PM is this one-sided choice).
//
// Determinism: every random number comes from the caller's SplitMix64 through arithmetic only,
// so the same seed and inputs give the same plan on every platform.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "common/fixed_error.hpp"
#include "common/fixed_vector.hpp"
#include "common/rng.hpp"
#include "common/vec2.hpp"
#include "planning/free_space.hpp"
#include "planning/minmax_assignment.hpp"
#include "planning/occupancy_grid.hpp"
#include "planning/pm_planner.hpp"
#include "planning/travel_table.hpp"

namespace commap::planning {

inline constexpr std::size_t kRmMaxFollowers = MinMaxAssigner::kMaxFollowers;  // 5
inline constexpr std::size_t kRmMaxWaypoints = MinMaxAssigner::kMaxWaypoints;  // 12

struct RmPlanInput {
  Vec2 leader;                          // current positions
  std::span<const Vec2> followers;      // 1..kRmMaxFollowers
  std::span<const Vec2> other_centres;  // the centres other leaders are mapping (P_c)
  double range_m = 50.0;                // R_c: the regions' radius
  double d_min_m = 20.0;                // centres' and waypoints' spacing
  int regions = 100;                    // n_s^RM, 1..kMaxRegions
  int waypoints = 2;                    // n_w, 1..kRmMaxWaypoints
  std::uint64_t assignment_work = 100'000'000;  // MinMaxAssigner's budget
};

struct RmFollowerPlan {
  Vec2 safe;                                   // S_f: where it waits for the leader
  bool safe_is_waypoint = false;               // safe came from W (phase one of line 6)
  FixedVector<Vec2, kRmMaxWaypoints> path;     // P_f: the waypoints after safe, in order
  Vec2 backup;                                 // B_f
  double to_safe_m = 0.0;                      // travel from its position to safe
  double path_m = 0.0;                         // travel from safe along path (the assignment's)
};

enum class RmStatus : std::uint8_t {
  kOk,
  kBadInput,      // see RmPlan::error
  kNoRegion,      // no candidate region could be drawn or every one was pruned / stopped
  kNoWaypoint,    // the chosen region has no free grid point (cannot happen for a drawn centre)
  kAssignFailed,  // MinMaxAssigner refused its input (error has its message)
};

struct RmPlan {
  RmStatus status = RmStatus::kBadInput;
  // Names the input and what is wrong; empty when kOk. Fixed, not an Error: plan() runs in the
  // robot's planning job, which must not allocate (RmPlanner.PlanDoesNotAllocate).
  FixedError error;
  bool found() const { return status == RmStatus::kOk; }

  Vec2 centre;                                  // p_c
  double score = 0.0;                           // R*'s mean utility
  double leader_travel_m = 0.0;                 // from the leader to the centre
  FixedVector<Vec2, kRmMaxWaypoints> waypoints; // W as line 5 chose it (before line 6)
  std::array<RmFollowerPlan, kRmMaxFollowers> followers{};
  std::size_t follower_count = 0;
  double longest_m = 0.0;          // max over followers of to_safe_m + path_m
  bool assignment_optimal = false; // MinMaxAssigner proved its assignment optimal

  int regions_sampled = 0;  // centres drawn
  int regions_pruned = 0;   // of them, within d_min of another leader's centre
  int regions_scored = 0;
  int grid_points = 0;      // free grid points of R*
  int failed_draws = 0;     // region points that could not be drawn
  bool stopped = false;     // the StopFn ended the region search early
};

class RmPlanner {
 public:
  static constexpr std::size_t kMaxRegions = 1000;
  static constexpr std::size_t kRegionPoints = 32;  // pairs scored per region
  static constexpr std::size_t kMaxGrid = 2048;     // waypoint candidates in a region
  static constexpr int kDrawTries = 64;

  // pm gives link_guaranteed (the same guarantee as PM's backups); all must outlive the planner.
  RmPlanner(const OccupancyGrid& grid, const FreeSpace& free_space, const TravelTable& travel, const PmPlanner& pm);

  // Algorithm 2 lines 1 and 3-8 (the caller fitted the GP, line 2). Never allocates.
  RmPlan plan(const RmPlanInput& in, SplitMix64& rng, UtilityFn utility, void* utility_ctx, StopFn stop = nullptr,
              void* stop_ctx = nullptr);

 private:
  const OccupancyGrid& grid_;
  const FreeSpace& free_;
  const TravelTable& travel_;
  const PmPlanner& pm_;
  MinMaxAssigner assigner_;

  void score(std::span<const PairCandidate> pairs, std::span<double> out, UtilityFn utility, void* ctx);

  std::vector<Vec2> centres_;           // kMaxRegions
  std::vector<double> region_sum_;      // kMaxRegions
  std::vector<int> region_count_;       // kMaxRegions
  std::vector<PairCandidate> batch_;    // PmPlanner::kBatch
  std::vector<int> batch_region_;       // which region each pair of the batch scores
  std::vector<double> batch_utility_;
  std::vector<Vec2> grid_points_;       // kMaxGrid
  std::vector<double> grid_score_;
  std::vector<TravelTable::Place> grid_places_;
  std::vector<std::uint8_t> grid_safe_;  // link to the centre guaranteed
  std::vector<double> matrix_;          // (kRmMaxFollowers + kRmMaxWaypoints)^2
};

}  // namespace commap::planning
