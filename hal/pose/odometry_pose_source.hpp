// Dead reckoning: the base's odometry (OdometrySample, filled by the Kobuki driver's odometry)
// placed in the map frame from a known start pose, with a covariance that grows with the
// distance and rotation travelled. Never allocates.
#pragma once

#include <optional>

#include "hal/pose/odometry_sample.hpp"
#include "hal/pose_source.hpp"

namespace commap::hal {

struct DeadReckoningConfig {
  // Variance added per metre travelled to x and to y (m^2 / m), per radian turned to yaw
  // (rad^2 / rad), and per metre travelled to yaw (rad^2 / m; wheel slip skews the heading).
  // Defaults are in the range reported for Kobuki-class bases with gyro heading.
  double var_xy_per_metre = 0.0004;
  double var_yaw_per_radian = 0.0001;
  double var_yaw_per_metre = 0.00005;
  Nanos max_age = 200 * kNanosPerMilli;  // odometry older than this is not served (base lost)
};

class OdometryPoseSource final : public PoseSource {
 public:
  // start: where the odometry frame's first sample is in the map (with its covariance).
  OdometryPoseSource(const DeadReckoningConfig& config, const PoseEstimate& start)
      : config_(config), anchor_map_(start), current_(start) {}

  // One odometry sample from the base. Samples older than the previous one are ignored.
  void update(const OdometrySample& s);
  // Re-anchors: the latest odometry sample is at map pose p from now on (e.g. after a
  // localiser fix). Covariance restarts from p's.
  void reset(const PoseEstimate& p);

  std::optional<PoseEstimate> pose(Nanos now) override;
  std::uint64_t out_of_order() const { return out_of_order_; }

 private:
  DeadReckoningConfig config_;
  PoseEstimate anchor_map_;             // map pose of anchor_odom_
  std::optional<OdometrySample> anchor_odom_;
  std::optional<OdometrySample> last_;
  PoseEstimate current_;
  std::uint64_t out_of_order_ = 0;
};

}  // namespace commap::hal
