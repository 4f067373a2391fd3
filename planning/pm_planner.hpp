// The Pairwise Mapping planner of the seed (000, Algorithm 1), for one leader-follower pair:
// joint waypoints of the other pairs from their broadcast paths at constant speed; n_s^PM
// candidate pairs within R_c sampled from free space, pruned when closer than d_min in travel
// distance to another pair's joint waypoints; the pair with the largest utility (the GP's
// variance both ways, supplied by the caller: planning/ does not know the GP); min-max
// assignment of its two targets; backups with a guaranteed link (within R_c / 3, or R_c / 2 with
// line of sight). Fixed memory after construction, bounded: it stops sampling when told to and
// returns the best pair found.
//
// "Closer than d_min to another pair's joint waypoints", precisely: a candidate (a, b) is close
// to a joint waypoint (l, f) when, in the better of the two matchings, both ends are within d_min
// travel distance (TravelTable): (d(a, l) < d_min and d(b, f) < d_min) or (d(a, f) < d_min and
// d(b, l) < d_min). A candidate close to any joint waypoint is pruned (never scored).
//
// Determinism: every random number comes from the caller's SplitMix64 through arithmetic only
// (no std distributions, no trigonometry), so the same seed and inputs give the same plan, bit
// for bit, on every platform.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "common/capacities.hpp"
#include "common/rng.hpp"
#include "common/vec2.hpp"
#include "planning/free_space.hpp"
#include "planning/occupancy_grid.hpp"
#include "planning/path.hpp"
#include "planning/travel_table.hpp"

namespace commap::planning {

// A place pair of a candidate, with the walls the straight segment between them crosses in the
// map (the map-aware GP mean needs them).
struct PairCandidate {
  Vec2 a, b;
  std::uint16_t walls = 0;
};

// Where another pair will be together: leader and follower positions at the same time.
struct JointWaypoint {
  Vec2 leader, follower;
};

// Positions along two paths walked at the same constant speed, every step_m of travel, until
// both ended (the shorter one waits at its end). Returns how many were written to out.
// The first entry is both paths' first points, the last both paths' ends. When out cannot hold
// them all, the step is widened so that they fit (the ends are always there). 0 when either
// path is empty, step_m is not a positive finite number, out is empty, or a point is not finite.
std::size_t extrapolate_joint(std::span<const Vec2> leader_path, std::span<const Vec2> follower_path,
                              double step_m, std::span<JointWaypoint> out);

// A uniform point of the disc of radius r around c (rejection from the square: arithmetic only,
// so the same on every platform), free and in `component`; false after `tries` misses. The PM
// and RM planners draw their candidates with it.
bool draw_near(const FreeSpace& fs, SplitMix64& rng, Vec2 c, double r, int component, int tries, Vec2& out);

struct PmPlanInput {
  Vec2 leader, follower;                 // current positions
  std::span<const JointWaypoint> joint;  // of every other pair
  double range_m = 50.0;                 // R_c
  double d_min_m = 20.0;
  int candidates = 10000;                // n_s^PM
};

// Fills utility[i] for candidates[i] (both spans the same size). The firmware passes the GP's
// pm_utility: latent variance of (a, b) plus that of (b, a).
using UtilityFn = void (*)(void* context, std::span<const PairCandidate> candidates, std::span<double> utility);
// Asked between batches of candidates; true stops the search (the best so far is returned).
using StopFn = bool (*)(void* context);

struct PmPlan {
  bool found = false;
  Vec2 leader_target, follower_target;
  Vec2 leader_backup, follower_backup;
  double utility = 0.0;
  double leader_travel_m = 0.0, follower_travel_m = 0.0;  // from current positions to targets
  int sampled = 0;      // candidate pairs drawn
  int pruned = 0;       // of them, too close to another pair's joint waypoints
  int scored = 0;       // utilities computed
  int failed_draws = 0; // draws that found no second place within range (not counted in sampled)
};

// Told about every candidate drawn, pruned or not (tests and diagnostics; nullptr by default).
using CandidateObserver = void (*)(void* context, const PairCandidate& candidate, bool pruned);

class PmPlanner {
 public:
  static constexpr std::size_t kMaxCandidates = 10000;
  static constexpr std::size_t kBatch = 500;  // candidates scored per utility call
  // Joint waypoints resolved to travel-table places once per plan: what a firmware plan job
  // carries (common/capacities.hpp); more are still honoured, resolved at each check (slower).
  static constexpr std::size_t kMaxJoint = capacity::kMaxJointWaypoints;
  static constexpr int kDrawTries = 64;  // tries for the second place of a candidate
  // Backups: places drawn around each target and along the segment between them.
  static constexpr std::size_t kBackupRandom = 384;
  static constexpr std::size_t kBackupSegment = 64;

  PmPlanner(const OccupancyGrid& grid, const FreeSpace& free_space, const TravelTable& travel);

  // Algorithm 1 lines 1-2 and 4-7 (the caller fitted the GP, line 3). Never allocates.
  PmPlan plan(const PmPlanInput& in, SplitMix64& rng, UtilityFn utility, void* utility_ctx,
              StopFn stop = nullptr, void* stop_ctx = nullptr);

  // The pair of places closest to the two targets (the larger of the two moves smallest) whose
  // link is guaranteed: within range / 3, or range / 2 with line of sight. The targets
  // themselves when they already are.
  // How: the candidates are both targets, up to kBackupSegment free places evenly along the
  // segment between them, and kBackupRandom free places drawn in the discs around each target
  // reaching the segment's middle (all in the targets' component); of every ordered pair
  // (leader's place, follower's place) with a guaranteed link, the one whose larger travel
  // distance (TravelTable) from its target is smallest (the first found on ties). The pair
  // (leader target, leader target) always qualifies, so there is always an answer. Line of sight
  // is the radio's: grid_line_of_sight on the occupancy grid. Not thread-safe (uses the
  // planner's buffers).
  void backups(Vec2 leader_target, Vec2 follower_target, double range_m, SplitMix64& rng,
               Vec2& leader_backup, Vec2& follower_backup) const;

  // The guarantee backups() gives: |a - b| <= range / 3, or <= range / 2 with line of sight.
  bool link_guaranteed(Vec2 a, Vec2 b, double range_m) const;

  void set_observer(CandidateObserver observer, void* context) {
    observer_ = observer;
    observer_ctx_ = context;
  }

 private:
  const OccupancyGrid& grid_;
  const FreeSpace& free_;
  const TravelTable& travel_;
  bool close_to_joint(const TravelTable::Place& a, const TravelTable::Place& b, std::span<const JointWaypoint> joint,
                      double d_min) const;

  std::vector<PairCandidate> batch_;  // kBatch, sized at construction
  std::vector<double> utility_;
  std::vector<TravelTable::Place> joint_places_;  // 2 per joint waypoint (leader, follower)
  // backups()'s candidates and their travel distances from each target (logically const).
  mutable std::vector<Vec2> backup_points_;
  mutable std::vector<double> backup_from_leader_, backup_from_follower_;
  CandidateObserver observer_ = nullptr;
  void* observer_ctx_ = nullptr;
};

// The free cell nearest p (its centre) within max_m, p itself when it is free; false when there is
// none. Positions measured slightly inside an inflated wall still get a component and distances.
// Searches at most 64 cells each way (a larger max_m is cut to that).
bool nearest_free(const FreeSpace& free_space, Vec2 p, double max_m, Vec2& out);

// RAND: a random free destination in the component of `from` (of the nearest free place within
// 0.5 m when from is not free; anywhere in the free space when there is none). false when the
// free space is empty. Uniform over the component's area, deterministic for a seed.
bool random_destination(const FreeSpace& free_space, Vec2 from, SplitMix64& rng, Vec2& out);

}  // namespace commap::planning
