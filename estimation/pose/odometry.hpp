// Dead-reckoning odometry for a differential-drive base with wrapping 16-bit wheel encoders and
// an absolute gyro heading that cannot be reset (the Kobuki's). Pure: readings in, pose out.
#pragma once

#include <cstdint>

#include "common/odometry_reading.hpp"
#include "common/pose.hpp"

namespace commap::estimation {

struct OdometryConfig {
  double metres_per_tick = 0.000085292090497737556558;  // Kobuki: 2578.33 ticks per revolution
  double track_width_m = 0.230;
  // Plausibility bounds for one step: a step beyond them is a corrupted reading that passed the
  // 8-bit checksum, and is skipped (the absolute counters make the next step whole again).
  double max_wheel_speed_m_s = 1.0;   // the base's limit is 0.7 m/s
  double max_turn_rate_rad_s = 5.0;   // the base's limit is 180 deg/s
  double step_slack_m = 0.002;
  double step_slack_rad = 0.02;
  // This many rejected steps in a row mean the reference itself was corrupted (or the base was
  // power cycled): the next reading becomes the new reference.
  int rebase_after_rejections = 5;
};

class Odometry {
 public:
  explicit Odometry(const OdometryConfig& config = {}) : config_(config) {}

  // Integrates one reading. The first reading (and the first after rebase(), or one flagged
  // `rebase`) only takes the reference counters. Returns false when the step was rejected as
  // implausible.
  bool update(const OdometryReading& r);
  // Sets the pose (and the gyro offset, so the gyro heading reads pose.yaw from now on).
  void reset(const Pose2& pose = {});
  // Forgets the reference counters (after a reconnect or a base power cycle) but keeps the pose:
  // the next reading re-bases encoders and the gyro offset.
  void rebase() { have_reference_ = false; }

  const Pose2& pose() const { return pose_; }
  double linear_velocity() const { return v_; }   // m/s, from the last accepted step
  double angular_velocity() const { return w_; }  // rad/s
  std::uint64_t steps() const { return steps_; }
  std::uint64_t rejected_steps() const { return rejected_; }
  std::uint64_t forced_rebases() const { return forced_rebases_; }

 private:
  OdometryConfig config_;
  Pose2 pose_;
  bool have_reference_ = false;
  bool rebase_heading_ = true;
  OdometryReading last_;
  double heading_offset_ = 0.0;  // gyro heading that corresponds to pose yaw = 0
  double v_ = 0.0, w_ = 0.0;
  std::uint64_t steps_ = 0, rejected_ = 0, forced_rebases_ = 0;
  int consecutive_rejections_ = 0;
};

}  // namespace commap::estimation
