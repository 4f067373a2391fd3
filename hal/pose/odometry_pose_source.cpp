// Dead reckoning: rigid transform from the odometry frame to the map frame, growing covariance.
#include "hal/pose/odometry_pose_source.hpp"

#include <cmath>
#include <numbers>

namespace commap::hal {
namespace {
double wrap(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}
}  // namespace

void OdometryPoseSource::update(const OdometrySample& s) {
  if (last_ && s.stamp < last_->stamp) {
    ++out_of_order_;
    return;
  }
  if (!anchor_odom_) anchor_odom_ = s;
  if (last_) {
    const double d = std::hypot(s.x - last_->x, s.y - last_->y);
    const double turn = std::abs(wrap(s.yaw - last_->yaw));
    current_.covariance[0] += config_.var_xy_per_metre * d;
    current_.covariance[3] += config_.var_xy_per_metre * d;
    current_.covariance[5] += config_.var_yaw_per_radian * turn + config_.var_yaw_per_metre * d;
  }
  last_ = s;
  // The sample relative to the anchor, in the anchor's own frame, then placed at the anchor's
  // map pose.
  const OdometrySample& a = *anchor_odom_;
  const double dx = s.x - a.x;
  const double dy = s.y - a.y;
  const double ca = std::cos(-a.yaw), sa = std::sin(-a.yaw);
  const double lx = ca * dx - sa * dy;
  const double ly = sa * dx + ca * dy;
  const double cm = std::cos(anchor_map_.yaw), sm = std::sin(anchor_map_.yaw);
  current_.x = anchor_map_.x + cm * lx - sm * ly;
  current_.y = anchor_map_.y + sm * lx + cm * ly;
  current_.yaw = wrap(anchor_map_.yaw + (s.yaw - a.yaw));
  current_.stamp = s.stamp;
}

void OdometryPoseSource::reset(const PoseEstimate& p) {
  anchor_map_ = p;
  current_ = p;
  anchor_odom_ = last_;
  if (last_) current_.stamp = last_->stamp;
}

std::optional<PoseEstimate> OdometryPoseSource::pose(Nanos now) {
  if (!last_ || now - last_->stamp > config_.max_age) return std::nullopt;
  return current_;
}

}  // namespace commap::hal
