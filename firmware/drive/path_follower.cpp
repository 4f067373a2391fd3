// Following a waypoint path (see path_follower.hpp).
#include "firmware/drive/path_follower.hpp"

#include <algorithm>
#include <cmath>

namespace commap::firmware {

void PathFollower::start(const planning::Path& path) {
  path_ = path;
  next_ = 1;
  active_ = path_.waypoints.size() >= 1;
}

void PathFollower::clear() {
  path_.waypoints.clear();
  active_ = false;
  next_ = 1;
  last_v_ = 0.0;
}

double PathFollower::remaining_m(const Pose2& pose) const {
  if (!active_ || path_.waypoints.empty()) return 0.0;
  const auto& w = path_.waypoints;
  std::size_t i = std::min(next_, w.size() - 1);
  double sum = distance(Vec2{pose.x, pose.y}, w[i]);
  for (std::size_t k = i + 1; k < w.size(); ++k) sum += distance(w[k - 1], w[k]);
  return sum;
}

Command PathFollower::update(const Pose2& pose, double dt_s) {
  Command c;
  if (!active_ || path_.waypoints.empty()) {
    last_v_ = 0.0;
    return c;
  }
  const auto& w = path_.waypoints;
  const Vec2 p{pose.x, pose.y};
  const Vec2 goal = w[w.size() - 1];
  const double to_goal = distance(p, goal);
  if (to_goal <= config_.arrive_radius_m) {
    active_ = false;
    last_v_ = 0.0;
    c.arrived = true;
    return c;
  }
  // Follow the current segment (previous waypoint to the next): aim a short way ahead of the
  // robot's projection onto it, never beyond its end, so that the robot stays on the segment
  // and reaches each corner before turning (the path keeps a robot radius from the walls only
  // along its segments: cutting a corner would graze the wall).
  if (next_ >= w.size()) next_ = w.size() - 1;
  Vec2 carrot = w[next_];
  while (next_ >= 1) {
    const Vec2 a = w[next_ - 1], b = w[next_];
    const double len = distance(a, b);
    const Vec2 d = len > 1e-9 ? Vec2{(b.x - a.x) / len, (b.y - a.y) / len} : Vec2{0.0, 0.0};
    const double along = std::clamp((p.x - a.x) * d.x + (p.y - a.y) * d.y, 0.0, len);
    const bool passed = len - along < config_.waypoint_radius_m || distance(p, b) < config_.waypoint_radius_m;
    if (passed && next_ + 1 < w.size()) {
      ++next_;
      continue;
    }
    const double ahead = std::min(len, along + config_.lookahead_m);
    carrot = {a.x + d.x * ahead, a.y + d.y * ahead};
    break;
  }
  const double bearing = std::atan2(carrot.y - p.y, carrot.x - p.x);
  const double err = wrap_angle(bearing - pose.yaw);
  c.w = std::clamp(config_.heading_gain * err, -config_.max_turn_rad_s, config_.max_turn_rad_s);
  double v = 0.0;
  if (std::fabs(err) < config_.turn_in_place_rad) {
    const double c2 = std::cos(err);
    v = config_.cruise_m_s * c2 * c2;
    v = std::min(v, 0.15 + 0.8 * to_goal);  // slow into the goal
  }
  v = std::min(v, last_v_ + config_.accel_m_s2 * std::max(0.0, dt_s));
  last_v_ = v;
  c.v = v;
  return c;
}

}  // namespace commap::firmware
