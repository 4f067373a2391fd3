// Dead reckoning: odometry, a rigid transform into the map frame, growing covariance.
#include "estimation/pose/dead_reckoning.hpp"

#include <cmath>

namespace commap::estimation {

bool DeadReckoning::update(const OdometryReading& r) {
  const bool ok = odometry_.update(r);
  if (ok) update_pose(odometry_.pose(), r.stamp);
  return ok;
}

void DeadReckoning::update_pose(const Pose2& odom, std::int64_t stamp) {
  if (last_ && stamp < last_->stamp) {
    ++out_of_order_;
    return;
  }
  const Sample s{odom, stamp};
  if (!anchor_odom_) anchor_odom_ = s;
  if (last_) {
    const double d = std::hypot(s.pose.x - last_->pose.x, s.pose.y - last_->pose.y);
    const double turn = std::abs(wrap_angle(s.pose.yaw - last_->pose.yaw));
    current_.covariance[0] += config_.var_xy_per_metre * d;
    current_.covariance[3] += config_.var_xy_per_metre * d;
    current_.covariance[5] += config_.var_yaw_per_radian * turn + config_.var_yaw_per_metre * d;
  }
  last_ = s;
  // The sample relative to the anchor, in the anchor's own frame, then placed at the anchor's
  // map pose.
  const Pose2& a = anchor_odom_->pose;
  const double dx = s.pose.x - a.x;
  const double dy = s.pose.y - a.y;
  const double ca = std::cos(-a.yaw), sa = std::sin(-a.yaw);
  const double lx = ca * dx - sa * dy;
  const double ly = sa * dx + ca * dy;
  const double cm = std::cos(anchor_map_.yaw), sm = std::sin(anchor_map_.yaw);
  current_.x = anchor_map_.x + cm * lx - sm * ly;
  current_.y = anchor_map_.y + sm * lx + cm * ly;
  current_.yaw = wrap_angle(anchor_map_.yaw + (s.pose.yaw - a.yaw));
  current_.stamp = s.stamp;
}

void DeadReckoning::reset(const PoseEstimate& p) {
  anchor_map_ = p;
  current_ = p;
  anchor_odom_ = last_;
  if (last_) current_.stamp = last_->stamp;
}

std::optional<PoseEstimate> DeadReckoning::pose(std::int64_t now) const {
  if (!last_ || now - last_->stamp > config_.max_age_ns) return std::nullopt;
  return current_;
}

}  // namespace commap::estimation
