// Drives a differential base along a path of waypoints: it heads for each waypoint in turn,
// steering onto the segment a short way ahead, turning in place when it is far off the heading, and slows down into the goal. Pure
// (pose in, velocity out); never allocates.
#pragma once

#include <cstddef>

#include "common/pose.hpp"
#include "planning/path.hpp"

namespace commap::firmware {

struct FollowerConfig {
  double cruise_m_s = 0.45;
  double max_turn_rad_s = 1.2;
  // A waypoint counts as passed within this distance. Paths are string-pulled on the free space
  // inflated by the robot's radius, so they run a radius from the walls at corners: passing a
  // corner waypoint farther off would cut the corner into the wall.
  double waypoint_radius_m = 0.15;
  double lookahead_m = 0.3;        // the aim point's lead along the current segment
  double arrive_radius_m = 0.4;
  double turn_in_place_rad = 0.5;  // heading error beyond which the base only turns
  double heading_gain = 2.0;       // rad/s per rad of heading error
  double accel_m_s2 = 0.5;         // speed may rise this fast (the Kobuki's comfortable ramp)
};

struct Command {
  double v = 0.0, w = 0.0;
  bool arrived = false;
};

class PathFollower {
 public:
  explicit PathFollower(const FollowerConfig& config = {}) : config_(config) {}
  // Starts a new path (copied; the follower keeps its own).
  void start(const planning::Path& path);
  void clear();
  bool active() const { return active_; }
  const planning::Path& path() const { return path_; }
  // The waypoint being approached (those before it are passed).
  std::size_t next() const { return next_; }
  // The next command at `pose`; dt is the time since the last call (for the speed ramp).
  Command update(const Pose2& pose, double dt_s);
  double remaining_m(const Pose2& pose) const;

 private:
  FollowerConfig config_;
  planning::Path path_;
  std::size_t next_ = 1;  // the waypoint being approached
  bool active_ = false;
  double last_v_ = 0.0;
};

}  // namespace commap::firmware
