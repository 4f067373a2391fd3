// Dead reckoning, the robot's one pose estimator from its own sensors: the base's raw encoder
// and gyro samples integrated by Odometry, placed in the map frame from a known start pose, with
// a covariance that grows with the distance and rotation travelled. Pure and fixed-size: samples
// and times in, a PoseEstimate out; never allocates.
#pragma once

#include <cstdint>
#include <optional>

#include "common/odometry_reading.hpp"
#include "common/pose.hpp"
#include "estimation/pose/odometry.hpp"

namespace commap::estimation {

struct DeadReckoningConfig {
  OdometryConfig odometry;
  // Variance added per metre travelled to x and to y (m^2 / m), per radian turned to yaw
  // (rad^2 / rad), and per metre travelled to yaw (rad^2 / m; wheel slip skews the heading).
  // Defaults are in the range reported for Kobuki-class bases with gyro heading.
  double var_xy_per_metre = 0.0004;
  double var_yaw_per_radian = 0.0001;
  double var_yaw_per_metre = 0.00005;
  std::int64_t max_age_ns = 200'000'000;  // odometry older than this is not served (base lost)
};

class DeadReckoning {
 public:
  // start: where the odometry frame's first sample is in the map (with its covariance).
  DeadReckoning(const DeadReckoningConfig& config, const PoseEstimate& start)
      : config_(config), odometry_(config.odometry), anchor_map_(start), current_(start) {}

  // One raw sample from the base (MotorBase::take_odometry): integrated by Odometry, then placed
  // in the map. Returns false when Odometry refused the step as implausible.
  bool update(const OdometryReading& r);
  // One odometry-frame pose at clock time `stamp` (ns): the second stage of update(), public
  // for bases that integrate their own odometry. Samples older than the previous one are ignored.
  void update_pose(const Pose2& odom, std::int64_t stamp);
  // Re-anchors: the latest odometry sample is at map pose p from now on (e.g. after a localiser
  // fix). Covariance restarts from p's.
  void reset(const PoseEstimate& p);

  // The latest estimate, or nullopt when there is none or it is older than max_age at `now`.
  std::optional<PoseEstimate> pose(std::int64_t now) const;
  const Odometry& odometry() const { return odometry_; }
  std::uint64_t out_of_order() const { return out_of_order_; }

 private:
  struct Sample {
    Pose2 pose;
    std::int64_t stamp = 0;
  };
  DeadReckoningConfig config_;
  Odometry odometry_;
  PoseEstimate anchor_map_;  // map pose of anchor_odom_
  std::optional<Sample> anchor_odom_;
  std::optional<Sample> last_;
  PoseEstimate current_;
  std::uint64_t out_of_order_ = 0;
};

}  // namespace commap::estimation
