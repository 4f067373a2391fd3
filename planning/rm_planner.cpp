// The RM planner (seed 000, Algorithm 2): region sampling and scoring, greedy waypoints, the
// followers' safe destinations, the min-max path assignment and the backups (see rm_planner.hpp).
#include "planning/rm_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "planning/wall_count.hpp"

namespace commap::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A finite stand-in for "unreachable" in the assignment's matrix (it refuses infinities); all
// places are drawn in the leader's component, so it only guards against a travel table gap.
constexpr double kFar = 1e7;

bool finite(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

void set_error(RmPlan& out, RmStatus status, const char* what) {
  out.status = status;
  out.error.set("%s", what);
}


}  // namespace

RmPlanner::RmPlanner(const OccupancyGrid& grid, const FreeSpace& free_space, const TravelTable& travel,
                     const PmPlanner& pm)
    : grid_(grid),
      free_(free_space),
      travel_(travel),
      pm_(pm),
      centres_(kMaxRegions),
      region_sum_(kMaxRegions),
      region_count_(kMaxRegions),
      batch_(PmPlanner::kBatch),
      batch_region_(PmPlanner::kBatch),
      batch_utility_(PmPlanner::kBatch),
      grid_points_(kMaxGrid),
      grid_score_(kMaxGrid),
      grid_places_(kMaxGrid),
      grid_safe_(kMaxGrid),
      matrix_((kRmMaxFollowers + kRmMaxWaypoints) * (kRmMaxFollowers + kRmMaxWaypoints)) {}

void RmPlanner::score(std::span<const PairCandidate> pairs, std::span<double> out, UtilityFn utility, void* ctx) {
  utility(ctx, pairs, out);
  for (double& u : out)
    if (!std::isfinite(u)) u = 0.0;  // a NaN from the GP counts as no information, not as a win
}

RmPlan RmPlanner::plan(const RmPlanInput& in, SplitMix64& rng, UtilityFn utility, void* utility_ctx, StopFn stop,
                       void* stop_ctx) {
  RmPlan out;
  // ---- input ----
  if (utility == nullptr) return set_error(out, RmStatus::kBadInput, "utility: null"), out;
  if (!std::isfinite(in.range_m) || in.range_m <= 0.0)
    return set_error(out, RmStatus::kBadInput, "range_m: must be a positive finite number"), out;
  if (!std::isfinite(in.d_min_m) || in.d_min_m < 0.0)
    return set_error(out, RmStatus::kBadInput, "d_min_m: must be a finite number >= 0"), out;
  if (in.followers.empty() || in.followers.size() > kRmMaxFollowers)
    return set_error(out, RmStatus::kBadInput, "followers: must be 1..5"), out;
  if (in.regions < 1 || in.regions > static_cast<int>(kMaxRegions))
    return set_error(out, RmStatus::kBadInput, "regions: must be 1..1000"), out;
  if (in.waypoints < 1 || in.waypoints > static_cast<int>(kRmMaxWaypoints))
    return set_error(out, RmStatus::kBadInput, "waypoints: must be 1..12"), out;
  if (!finite(in.leader)) return set_error(out, RmStatus::kBadInput, "leader: position is not finite"), out;
  for (const Vec2 f : in.followers)
    if (!finite(f)) return set_error(out, RmStatus::kBadInput, "followers: a position is not finite"), out;
  for (const Vec2 c : in.other_centres)
    if (!finite(c)) return set_error(out, RmStatus::kBadInput, "other_centres: a centre is not finite"), out;
  Vec2 leader{};
  if (!nearest_free(free_, in.leader, 0.5, leader))
    return set_error(out, RmStatus::kBadInput, "leader: not within 0.5 m of the free space"), out;
  const int component = free_.component(leader);
  const double r = in.range_m;

  // ---- line 1: candidate regions, pruned near other leaders' centres ----
  std::size_t n_regions = 0;
  const double d_min = in.d_min_m;
  const double far2 = d_min * d_min * (1.0 + 1e-12);
  for (int k = 0; k < in.regions; ++k) {
    const auto c = free_.sample(rng, component);
    if (!c) break;
    ++out.regions_sampled;
    bool close = false;
    if (d_min > 0.0) {
      const TravelTable::Place pc = travel_.locate(*c);
      for (const Vec2 o : in.other_centres) {
        const double dx = o.x - c->x, dy = o.y - c->y;
        // Travel is never shorter than the straight line: far centres need no lookup.
        if (dx * dx + dy * dy > far2) continue;
        const TravelTable::Place po = travel_.locate(o);
        // A centre off the free space (another map frame, a drifting estimate) is compared straight.
        const double d = po.node >= 0 ? travel_.distance(pc, po) : TravelTable::straight(*c, o);
        if (d < d_min) {
          close = true;
          break;
        }
      }
    }
    if (close) {
      ++out.regions_pruned;
      continue;
    }
    centres_[n_regions] = *c;
    region_sum_[n_regions] = 0.0;
    region_count_[n_regions] = 0;
    ++n_regions;
  }
  if (n_regions == 0) return set_error(out, RmStatus::kNoRegion, "regions: none left after pruning"), out;

  // ---- line 3: mean utility of (centre, p) over points of each region, in batches ----
  std::size_t filled = 0;
  bool flushed = false;  // a batch was scored during the current region
  auto flush = [&]() {
    if (filled == 0) return;
    flushed = true;
    score(std::span<const PairCandidate>(batch_.data(), filled), std::span<double>(batch_utility_.data(), filled),
          utility, utility_ctx);
    for (std::size_t i = 0; i < filled; ++i) {
      region_sum_[static_cast<std::size_t>(batch_region_[i])] += batch_utility_[i];
      ++region_count_[static_cast<std::size_t>(batch_region_[i])];
    }
    filled = 0;
  };
  std::size_t regions_done = 0;  // regions whose points are all scored
  for (std::size_t g = 0; g < n_regions; ++g) {
    const Vec2 c = centres_[g];
    flushed = false;
    for (std::size_t k = 0; k < kRegionPoints; ++k) {
      Vec2 p{};
      if (!draw_near(free_, rng, c, r, component, kDrawTries, p)) {
        ++out.failed_draws;
        continue;
      }
      const auto walls = static_cast<std::uint16_t>(std::min(grid_wall_count(grid_, c, p), 0xffff));
      batch_[filled] = {c, p, walls};
      batch_region_[filled] = static_cast<int>(g);
      if (++filled == batch_.size()) flush();
    }
    regions_done = g + 1;
    // Asked once per scored batch, at the end of a region: after the last flush every region up
    // to this one is whole, so stopping leaves no half-scored region behind.
    if (stop != nullptr && flushed && g + 1 < n_regions && stop(stop_ctx)) {
      out.stopped = true;
      break;
    }
  }
  flush();

  // ---- line 4: the most uncertain region ----
  double best = -kInf;
  std::size_t best_g = 0;
  for (std::size_t g = 0; g < regions_done; ++g) {
    if (region_count_[g] == 0) continue;
    ++out.regions_scored;
    const double mean = region_sum_[g] / region_count_[g];
    if (mean > best) {  // the first of equal means
      best = mean;
      best_g = g;
    }
  }
  if (!(best > -kInf)) return set_error(out, RmStatus::kNoRegion, "regions: none could be scored"), out;
  const Vec2 centre = centres_[best_g];
  const TravelTable::Place centre_place = travel_.locate(centre);
  out.centre = centre;
  out.score = best;
  out.leader_travel_m = travel_.distance(travel_.locate(leader), centre_place);

  // ---- line 5: a grid of the region, scored paired with the centre; greedy spaced picks ----
  // Spacing: at most kMaxGrid points in the disc (pi r^2 / s^2), never finer than the map.
  const double step =
      std::max(free_.resolution(), r * std::sqrt(3.14159265358979323846 / static_cast<double>(kMaxGrid)) * 1.01);
  const int reach = static_cast<int>(std::floor(r / step));
  std::size_t n_grid = 0;
  for (int iy = -reach; iy <= reach && n_grid < kMaxGrid; ++iy) {
    for (int ix = -reach; ix <= reach && n_grid < kMaxGrid; ++ix) {
      const Vec2 p{centre.x + ix * step, centre.y + iy * step};
      if (TravelTable::straight(centre, p) > r || free_.component(p) != component) continue;
      grid_points_[n_grid] = p;
      grid_places_[n_grid] = travel_.locate(p);
      grid_safe_[n_grid] = pm_.link_guaranteed(centre, p, r) ? 1 : 0;
      ++n_grid;
    }
  }
  out.grid_points = static_cast<int>(n_grid);
  if (n_grid == 0) return set_error(out, RmStatus::kNoWaypoint, "region: no free grid point"), out;
  for (std::size_t i = 0; i < n_grid; i += batch_.size()) {
    const std::size_t n = std::min(batch_.size(), n_grid - i);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 p = grid_points_[i + k];
      batch_[k] = {centre, p, static_cast<std::uint16_t>(std::min(grid_wall_count(grid_, centre, p), 0xffff))};
    }
    score(std::span<const PairCandidate>(batch_.data(), n), std::span<double>(grid_score_.data() + i, n), utility,
          utility_ctx);
  }
  // Waypoint indices into the grid (so their places are at hand).
  std::array<std::size_t, kRmMaxWaypoints> chosen{};
  std::size_t n_chosen = 0;
  while (n_chosen < static_cast<std::size_t>(in.waypoints)) {
    double top = -kInf;
    std::size_t pick = n_grid;
    for (std::size_t i = 0; i < n_grid; ++i) {
      if (grid_score_[i] <= top) continue;
      bool spaced = true;
      for (std::size_t j = 0; j < n_chosen && spaced; ++j) {
        const std::size_t w = chosen[j];
        if (i == w) spaced = false;
        // The straight line is a lower bound on the travel: far in a straight line is far.
        else if (d_min > 0.0 && TravelTable::straight(grid_points_[i], grid_points_[w]) < d_min &&
                 travel_.distance(grid_places_[i], grid_places_[w]) < d_min)
          spaced = false;
      }
      if (!spaced) continue;
      top = grid_score_[i];
      pick = i;
    }
    if (pick == n_grid) break;
    chosen[n_chosen++] = pick;
    (void)out.waypoints.push_back(grid_points_[pick]);
  }

  // ---- line 6: safe destinations ----
  const std::size_t k = in.followers.size();
  out.follower_count = k;
  std::array<TravelTable::Place, kRmMaxFollowers> fplace{};
  for (std::size_t f = 0; f < k; ++f) {
    Vec2 at{};
    fplace[f] = travel_.locate(nearest_free(free_, in.followers[f], 0.5, at) ? at : in.followers[f]);
  }
  auto travel_from = [&](const TravelTable::Place& a, const TravelTable::Place& b, Vec2 pa, Vec2 pb) {
    const double d = travel_.distance(a, b);
    return std::isfinite(d) ? d : TravelTable::straight(pa, pb) + kFar;  // off the free space: last resort
  };
  std::array<bool, kRmMaxFollowers> assigned{};
  std::array<bool, kRmMaxWaypoints> taken{};
  std::array<std::size_t, kRmMaxFollowers> safe_grid{};  // grid index of each follower's safe place
  for (;;) {
    double d_best = kInf;
    std::size_t bf = k, bw = n_chosen;
    for (std::size_t f = 0; f < k; ++f) {
      if (assigned[f]) continue;
      for (std::size_t w = 0; w < n_chosen; ++w) {
        if (taken[w] || grid_safe_[chosen[w]] == 0) continue;
        const double d = travel_from(fplace[f], grid_places_[chosen[w]], in.followers[f], grid_points_[chosen[w]]);
        if (d < d_best) {
          d_best = d;
          bf = f;
          bw = w;
        }
      }
    }
    if (bf == k) break;
    assigned[bf] = true;
    taken[bw] = true;
    safe_grid[bf] = chosen[bw];
    out.followers[bf].safe = grid_points_[chosen[bw]];
    out.followers[bf].safe_is_waypoint = true;
    out.followers[bf].to_safe_m = d_best;
  }
  for (std::size_t f = 0; f < k; ++f) {
    if (assigned[f]) continue;
    double d_best = kInf;
    std::size_t pick = n_grid;
    for (std::size_t i = 0; i < n_grid; ++i) {
      if (grid_safe_[i] == 0) continue;
      const double d = travel_from(fplace[f], grid_places_[i], in.followers[f], grid_points_[i]);
      if (d < d_best) {
        d_best = d;
        pick = i;
      }
    }
    RmFollowerPlan& p = out.followers[f];
    if (pick < n_grid) {
      p.safe = grid_points_[pick];
      safe_grid[f] = pick;
      p.to_safe_m = d_best;
    } else {  // no grid point has a guaranteed link (a tiny range): wait by the centre
      p.safe = centre;
      safe_grid[f] = n_grid;
      p.to_safe_m = travel_from(fplace[f], centre_place, in.followers[f], centre);
    }
  }

  // ---- line 7: the remaining waypoints as open paths from the safe places, min-max ----
  std::array<std::size_t, kRmMaxWaypoints> rest{};  // grid indices
  std::size_t m = 0;
  for (std::size_t w = 0; w < n_chosen; ++w)
    if (!taken[w]) rest[m++] = chosen[w];
  const std::size_t n = k + m;
  auto node_place = [&](std::size_t i) -> TravelTable::Place {
    if (i < k) return safe_grid[i] < n_grid ? grid_places_[safe_grid[i]] : centre_place;
    return grid_places_[rest[i - k]];
  };
  auto node_point = [&](std::size_t i) -> Vec2 {
    return i < k ? out.followers[i].safe : grid_points_[rest[i - k]];
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      matrix_[i * n + j] = i == j ? 0.0 : std::min(travel_from(node_place(i), node_place(j), node_point(i), node_point(j)), kFar);
  AssignmentBudget budget;
  budget.max_work = in.assignment_work;
  const MinMaxAssignment a = assigner_.solve(std::span<const double>(matrix_.data(), n * n), k, m, budget);
  if (!a.ok()) {
    out.status = RmStatus::kAssignFailed;
    // The assigner's message names its input (the matrix); ours says it came from line 7.
    out.error.set("assignment: %.100s", a.error.c_str());
    return out;
  }
  out.assignment_optimal = a.proven_optimal;
  for (std::size_t f = 0; f < k; ++f) {
    RmFollowerPlan& p = out.followers[f];
    for (const std::uint8_t w : a.path(f)) (void)p.path.push_back(grid_points_[rest[w]]);
    p.path_m = a.travel[f];
    out.longest_m = std::max(out.longest_m, p.to_safe_m + p.path_m);
  }

  // ---- line 8: backups, with a guaranteed link to the centre where the leader stays ----
  for (std::size_t f = 0; f < k; ++f) {
    RmFollowerPlan& p = out.followers[f];
    const Vec2 end = p.path.empty() ? p.safe : p.path.back();
    p.backup = end;
    if (pm_.link_guaranteed(centre, end, r)) continue;
    const TravelTable::Place pe = travel_.locate(end);
    double d_best = kInf;
    for (std::size_t i = 0; i < n_grid; ++i) {
      if (grid_safe_[i] == 0) continue;
      const double d = travel_from(pe, grid_places_[i], end, grid_points_[i]);
      if (d < d_best) {
        d_best = d;
        p.backup = grid_points_[i];
      }
    }
    if (!(d_best < kInf)) p.backup = centre;
  }
  out.status = RmStatus::kOk;
  return out;
}

}  // namespace commap::planning
