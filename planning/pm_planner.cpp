// The PM planner (seed 000, Algorithm 1): joint waypoints, candidate sampling and pruning,
// batched scoring through the caller's utility, min-max assignment, backups; RAND's destination.
#include "planning/pm_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "planning/wall_count.hpp"

namespace commap::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool finite(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

// Walks a polyline by increasing arc length (one pass for all the positions).
class Walker {
 public:
  explicit Walker(std::span<const Vec2> path) : path_(path) {}
  Vec2 at(double s) {
    while (i_ + 1 < path_.size()) {
      const double len = TravelTable::straight(path_[i_], path_[i_ + 1]);
      if (done_ + len >= s) {
        if (len <= 0.0) return path_[i_];
        const double t = std::clamp((s - done_) / len, 0.0, 1.0);
        return path_[i_] + t * (path_[i_ + 1] - path_[i_]);
      }
      done_ += len;
      ++i_;
    }
    return path_.back();
  }

 private:
  std::span<const Vec2> path_;
  std::size_t i_ = 0;
  double done_ = 0.0;
};

double length(std::span<const Vec2> path) {
  double sum = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) sum += TravelTable::straight(path[i - 1], path[i]);
  return sum;
}


}  // namespace

bool draw_near(const FreeSpace& fs, SplitMix64& rng, Vec2 c, double r, int component, int tries, Vec2& out) {
  for (int k = 0; k < tries; ++k) {
    const double dx = (2.0 * rng.uniform() - 1.0) * r, dy = (2.0 * rng.uniform() - 1.0) * r;
    if (dx * dx + dy * dy > r * r) continue;
    const Vec2 p{c.x + dx, c.y + dy};
    if (TravelTable::straight(c, p) > r || fs.component(p) != component) continue;
    out = p;
    return true;
  }
  return false;
}

std::size_t extrapolate_joint(std::span<const Vec2> leader_path, std::span<const Vec2> follower_path, double step_m,
                              std::span<JointWaypoint> out) {
  if (leader_path.empty() || follower_path.empty() || out.empty() || !std::isfinite(step_m) || step_m <= 0.0) return 0;
  for (const Vec2 p : leader_path)
    if (!finite(p)) return 0;
  for (const Vec2 p : follower_path)
    if (!finite(p)) return 0;
  const double total = std::max(length(leader_path), length(follower_path));
  if (!std::isfinite(total)) return 0;
  // Positions at 0, step, 2 step, ... below total, then at total (both at their ends).
  const double steps = std::ceil(total / step_m);  // positions before the end
  double step = step_m;
  if (steps + 1.0 > static_cast<double>(out.size())) {
    if (out.size() == 1) {
      out[0] = {leader_path.back(), follower_path.back()};
      return 1;
    }
    step = total / static_cast<double>(out.size() - 1);
  }
  Walker leader(leader_path), follower(follower_path);
  std::size_t n = 0;
  for (std::size_t k = 0; n + 1 < out.size(); ++k) {
    const double s = static_cast<double>(k) * step;
    if (s >= total) break;
    out[n++] = {leader.at(s), follower.at(s)};
  }
  out[n++] = {leader_path.back(), follower_path.back()};
  return n;
}

bool nearest_free(const FreeSpace& fs, Vec2 p, double max_m, Vec2& out) {
  if (!finite(p)) return false;
  if (fs.is_free(p)) {
    out = p;
    return true;
  }
  if (!std::isfinite(max_m) || max_m <= 0.0) return false;
  const CellIndex c = fs.cell_of(p);
  // Bounded work whatever the caller asks: at most 64 cells each way.
  const int reach = static_cast<int>(std::min(64.0, std::ceil(max_m / fs.resolution())));
  double best = kInf;
  for (int dr = -reach; dr <= reach; ++dr) {
    for (int dc = -reach; dc <= reach; ++dc) {
      const CellIndex n{c.col + dc, c.row + dr};
      if (!fs.is_free(n)) continue;
      const double d = TravelTable::straight(fs.centre_of(n), p);
      if (d <= max_m && d < best) {
        best = d;
        out = fs.centre_of(n);
      }
    }
  }
  return best < kInf;
}

bool random_destination(const FreeSpace& free_space, Vec2 from, SplitMix64& rng, Vec2& out) {
  Vec2 at{};
  const int component = nearest_free(free_space, from, 0.5, at) ? free_space.component(at) : -1;
  const auto p = free_space.sample(rng, component);
  if (!p) return false;
  out = *p;
  return true;
}

PmPlanner::PmPlanner(const OccupancyGrid& grid, const FreeSpace& free_space, const TravelTable& travel)
    : grid_(grid), free_(free_space), travel_(travel), batch_(kBatch), utility_(kBatch), joint_places_(2 * kMaxJoint),
      backup_points_(2 + kBackupSegment + kBackupRandom), backup_from_leader_(backup_points_.size()),
      backup_from_follower_(backup_points_.size()) {}

bool PmPlanner::link_guaranteed(Vec2 a, Vec2 b, double range_m) const {
  const double d = TravelTable::straight(a, b);
  if (d <= range_m / 3.0) return true;
  return d <= range_m / 2.0 && grid_line_of_sight(grid_, a, b);
}

bool PmPlanner::close_to_joint(const TravelTable::Place& a, const TravelTable::Place& b,
                               std::span<const JointWaypoint> joint, double d_min) const {
  // Travel is never shorter than the straight line (TravelTable::distance is at least |a - b|),
  // so a joint waypoint whose ends are both farther in a straight line needs no table lookups.
  const double far2 = d_min * d_min * (1.0 + 1e-12);
  auto near = [&](const TravelTable::Place& p, const TravelTable::Place& q) {
    const double dx = p.p.x - q.p.x, dy = p.p.y - q.p.y;
    if (dx * dx + dy * dy > far2) return false;
    return travel_.distance(p, q) < d_min;
  };
  const std::size_t resolved = std::min(joint.size(), kMaxJoint);
  for (std::size_t j = 0; j < joint.size(); ++j) {
    TravelTable::Place l, f;
    if (j < resolved) {
      l = joint_places_[2 * j];
      f = joint_places_[2 * j + 1];
    } else {
      l = travel_.locate(joint[j].leader);
      f = travel_.locate(joint[j].follower);
    }
    if ((near(a, l) && near(b, f)) || (near(a, f) && near(b, l))) return true;
  }
  return false;
}

PmPlan PmPlanner::plan(const PmPlanInput& in, SplitMix64& rng, UtilityFn utility, void* utility_ctx, StopFn stop,
                       void* stop_ctx) {
  PmPlan out;
  if (utility == nullptr || !std::isfinite(in.range_m) || in.range_m <= 0.0) return out;
  // The robots' component: the leader's (or the follower's) place, or the nearest free one.
  Vec2 leader{}, follower{};
  const bool leader_ok = nearest_free(free_, in.leader, 0.5, leader);
  const bool follower_ok = nearest_free(free_, in.follower, 0.5, follower);
  if (!leader_ok && !follower_ok) return out;
  if (!leader_ok) leader = follower;
  if (!follower_ok) follower = leader;
  const int component = free_.component(leader);

  const std::size_t resolved = std::min(in.joint.size(), kMaxJoint);
  for (std::size_t j = 0; j < resolved; ++j) {
    joint_places_[2 * j] = travel_.locate(in.joint[j].leader);
    joint_places_[2 * j + 1] = travel_.locate(in.joint[j].follower);
  }
  const bool prune = std::isfinite(in.d_min_m) && in.d_min_m > 0.0 && !in.joint.empty();

  const int wanted = std::clamp(in.candidates, 0, static_cast<int>(kMaxCandidates));
  double best_u = -kInf;
  PairCandidate best{};
  std::size_t filled = 0;
  auto score = [&]() {
    utility(utility_ctx, std::span<const PairCandidate>(batch_.data(), filled), std::span<double>(utility_.data(), filled));
    for (std::size_t i = 0; i < filled; ++i) {
      if (utility_[i] > best_u) {  // NaN never wins; the first of equal utilities does
        best_u = utility_[i];
        best = batch_[i];
      }
    }
    out.scored += static_cast<int>(filled);
    filled = 0;
  };
  for (int k = 0; k < wanted; ++k) {
    const auto a = free_.sample(rng, component);
    if (!a) break;
    Vec2 b{};
    if (!draw_near(free_, rng, *a, in.range_m, component, kDrawTries, b)) {
      ++out.failed_draws;
      continue;
    }
    ++out.sampled;
    PairCandidate c{*a, b, 0};
    if (prune && close_to_joint(travel_.locate(c.a), travel_.locate(c.b), in.joint, in.d_min_m)) {
      ++out.pruned;
      if (observer_ != nullptr) observer_(observer_ctx_, c, true);
      continue;
    }
    c.walls = static_cast<std::uint16_t>(std::min(grid_wall_count(grid_, c.a, c.b), 0xffff));
    if (observer_ != nullptr) observer_(observer_ctx_, c, false);
    batch_[filled++] = c;
    if (filled == kBatch) {
      score();
      if (stop != nullptr && k + 1 < wanted && stop(stop_ctx)) break;
    }
  }
  if (filled > 0) score();
  if (!(best_u > -kInf)) return out;

  // Line 6: the assignment with the shorter longer travel.
  const TravelTable::Place pl = travel_.locate(leader), pf = travel_.locate(follower);
  const TravelTable::Place p1 = travel_.locate(best.a), p2 = travel_.locate(best.b);
  const double l1 = travel_.distance(pl, p1), f2 = travel_.distance(pf, p2);
  const double l2 = travel_.distance(pl, p2), f1 = travel_.distance(pf, p1);
  out.found = true;
  out.utility = best_u;
  if (std::max(l2, f1) < std::max(l1, f2)) {
    out.leader_target = best.b;
    out.follower_target = best.a;
    out.leader_travel_m = l2;
    out.follower_travel_m = f1;
  } else {
    out.leader_target = best.a;
    out.follower_target = best.b;
    out.leader_travel_m = l1;
    out.follower_travel_m = f2;
  }
  // Line 7.
  backups(out.leader_target, out.follower_target, in.range_m, rng, out.leader_backup, out.follower_backup);
  return out;
}

void PmPlanner::backups(Vec2 leader_target, Vec2 follower_target, double range_m, SplitMix64& rng,
                        Vec2& leader_backup, Vec2& follower_backup) const {
  leader_backup = leader_target;
  follower_backup = follower_target;
  if (link_guaranteed(leader_target, follower_target, range_m)) return;
  int component = free_.component(leader_target);
  if (component < 0) component = free_.component(follower_target);
  if (component < 0 || !finite(leader_target) || !finite(follower_target)) return;

  std::size_t n = 0;
  auto add = [&](Vec2 p) {
    if (free_.component(p) == component) backup_points_[n++] = p;
  };
  add(leader_target);
  add(follower_target);
  const Vec2 span = follower_target - leader_target;
  for (std::size_t k = 1; k <= kBackupSegment; ++k) {
    add(leader_target + (static_cast<double>(k) / static_cast<double>(kBackupSegment + 1)) * span);
  }
  const double reach = 0.5 * TravelTable::straight(leader_target, follower_target);
  for (std::size_t k = 0; k < kBackupRandom; ++k) {
    Vec2 p{};
    if (draw_near(free_, rng, k % 2 == 0 ? leader_target : follower_target, reach, component, 16, p)) add(p);
  }
  const TravelTable::Place tl = travel_.locate(leader_target), tf = travel_.locate(follower_target);
  for (std::size_t i = 0; i < n; ++i) {
    const TravelTable::Place p = travel_.locate(backup_points_[i]);
    // A target outside the free space (not from plan()) is reached by a straight move.
    backup_from_leader_[i] = tl.node >= 0 ? travel_.distance(tl, p) : TravelTable::straight(leader_target, p.p);
    backup_from_follower_[i] = tf.node >= 0 ? travel_.distance(tf, p) : TravelTable::straight(follower_target, p.p);
  }
  double best = kInf;
  for (std::size_t i = 0; i < n; ++i) {
    if (backup_from_leader_[i] >= best) continue;
    for (std::size_t j = 0; j < n; ++j) {
      const double cost = std::max(backup_from_leader_[i], backup_from_follower_[j]);
      if (cost >= best || !link_guaranteed(backup_points_[i], backup_points_[j], range_m)) continue;
      best = cost;
      leader_backup = backup_points_[i];
      follower_backup = backup_points_[j];
    }
  }
}

}  // namespace commap::planning
