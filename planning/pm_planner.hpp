// The Pairwise Mapping planner of the seed (000, Algorithm 1), for one leader-follower pair:
// joint waypoints of the other pairs from their broadcast paths at constant speed; n_s^PM
// candidate pairs within R_c sampled from free space, pruned when closer than d_min in travel
// distance to another pair's joint waypoints; the pair with the largest utility (the GP's
// variance both ways, supplied by the caller: planning/ does not know the GP); min-max
// assignment of its two targets; backups with a guaranteed link (within R_c / 3, or R_c / 2 with
// line of sight). Fixed memory after construction, bounded: it stops sampling when told to and
// returns the best pair found.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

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
std::size_t extrapolate_joint(std::span<const Vec2> leader_path, std::span<const Vec2> follower_path,
                              double step_m, std::span<JointWaypoint> out);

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
};

class PmPlanner {
 public:
  static constexpr std::size_t kMaxCandidates = 10000;
  static constexpr std::size_t kBatch = 500;  // candidates scored per utility call

  PmPlanner(const OccupancyGrid& grid, const FreeSpace& free_space, const TravelTable& travel);

  // Algorithm 1 lines 1-2 and 4-7 (the caller fitted the GP, line 3). Never allocates.
  PmPlan plan(const PmPlanInput& in, SplitMix64& rng, UtilityFn utility, void* utility_ctx,
              StopFn stop = nullptr, void* stop_ctx = nullptr);

  // The pair of places closest to the two targets (the larger of the two moves smallest) whose
  // link is guaranteed: within range / 3, or range / 2 with line of sight. The targets
  // themselves when they already are.
  void backups(Vec2 leader_target, Vec2 follower_target, double range_m, SplitMix64& rng,
               Vec2& leader_backup, Vec2& follower_backup) const;

 private:
  const OccupancyGrid& grid_;
  const FreeSpace& free_;
  const TravelTable& travel_;
  std::vector<PairCandidate> batch_;  // kBatch, sized at construction
  std::vector<double> utility_;
};

// RAND: a random free destination in the component of `from` (another one when from is not
// free). false when the free space is empty.
bool random_destination(const FreeSpace& free_space, Vec2 from, SplitMix64& rng, Vec2& out);

}  // namespace commap::planning
