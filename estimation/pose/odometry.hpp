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
  // A step is read from 16-bit counters, so it is unambiguous only while neither wheel can have
  // turned half their range (32768 ticks, 2.79 m: 2.79 s at max_wheel_speed_m_s) and the base's
  // millisecond clock difference (read as a signed 16-bit value, +-32.7 s) is whole: a step whose
  // own span, or whose span on the robot's clock, is longer than this may hide whole wraps of
  // either (a feedback gap), and is a new reference instead (`unbridged_gaps`): the caller
  // decides whether the robot can have moved meanwhile. The gyro heading wraps at +-pi: across a
  // step the base could turn half a circle in, the wheels' own turn (which cannot wrap here)
  // says which turn of the gyro's it was.
  double max_bridged_gap_s = 2.5;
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
  // Steps across a gap too long to read unambiguously (taken as new references, pose kept).
  std::uint64_t unbridged_gaps() const { return unbridged_gaps_; }

 private:
  // The base's 16-bit millisecond clock wraps every 65.5 s and a difference is read as +-32.7 s:
  // samples further apart than this on the robot's clock may be a whole wrap apart on the base's.
  static constexpr double kMaxHostSpanS = 30.0;
  bool gap_too_long(const OdometryReading& r) const;

  OdometryConfig config_;
  Pose2 pose_;
  bool have_reference_ = false;
  bool rebase_heading_ = true;
  OdometryReading last_;
  double heading_offset_ = 0.0;  // gyro heading that corresponds to pose yaw = 0
  double v_ = 0.0, w_ = 0.0;
  std::uint64_t steps_ = 0, rejected_ = 0, forced_rebases_ = 0, unbridged_gaps_ = 0;
  int consecutive_rejections_ = 0;
};

}  // namespace commap::estimation
