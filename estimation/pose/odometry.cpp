// Differential-drive odometry with gyro heading (see odometry.hpp).
#include "estimation/pose/odometry.hpp"

#include <cmath>

namespace commap::estimation {

void Odometry::reset(const Pose2& pose) {
  pose_ = {pose.x, pose.y, wrap_angle(pose.yaw)};
  v_ = w_ = 0.0;
  if (have_reference_ && last_.has_gyro) {
    heading_offset_ = last_.gyro_heading_rad - pose_.yaw;
    rebase_heading_ = false;
  } else {
    rebase_heading_ = true;
  }
}

bool Odometry::update(const OdometryReading& r) {
  if (r.rebase) have_reference_ = false;  // the base's counters restarted: not a step
  if (!have_reference_) {
    last_ = r;
    have_reference_ = true;
    rebase_heading_ = true;
  }
  if (r.has_gyro && rebase_heading_) {
    heading_offset_ = r.gyro_heading_rad - pose_.yaw;
    rebase_heading_ = false;
    last_.gyro_heading_rad = r.gyro_heading_rad;
    last_.has_gyro = true;
  }
  const double dt = wrapping_delta(r.timestamp_ms, last_.timestamp_ms) / 1000.0;
  const double dl = wrapping_delta(r.left_ticks, last_.left_ticks) * config_.metres_per_tick;
  const double dr = wrapping_delta(r.right_ticks, last_.right_ticks) * config_.metres_per_tick;
  const double span = dt > 0.0 ? dt : 0.0;
  const double max_step = config_.max_wheel_speed_m_s * span + config_.step_slack_m;
  double dtheta = (dr - dl) / config_.track_width_m;
  if (r.has_gyro && !rebase_heading_) {
    dtheta = wrap_angle((r.gyro_heading_rad - heading_offset_) - pose_.yaw);
  }
  const double max_turn = config_.max_turn_rate_rad_s * span + config_.step_slack_rad;
  if (std::abs(dl) > max_step || std::abs(dr) > max_step || std::abs(dtheta) > max_turn ||
      !std::isfinite(dtheta)) {
    // Keep the last accepted reference: the counters are absolute, so the next good reading
    // carries the whole motion since then.
    ++rejected_;
    if (++consecutive_rejections_ >= config_.rebase_after_rejections) {
      consecutive_rejections_ = 0;
      ++forced_rebases_;
      have_reference_ = false;
    }
    return false;
  }
  consecutive_rejections_ = 0;
  const double ds = 0.5 * (dl + dr);
  const double mid = pose_.yaw + 0.5 * dtheta;
  pose_.x += ds * std::cos(mid);
  pose_.y += ds * std::sin(mid);
  pose_.yaw = wrap_angle(pose_.yaw + dtheta);
  if (dt > 0.0) {
    v_ = ds / dt;
    w_ = dtheta / dt;
  }
  if (r.timestamp_ms != last_.timestamp_ms || dl != 0.0 || dr != 0.0) ++steps_;
  const bool had_gyro = last_.has_gyro;
  const double last_gyro = last_.gyro_heading_rad;
  last_ = r;
  if (!r.has_gyro) { last_.has_gyro = had_gyro; last_.gyro_heading_rad = last_gyro; }
  return true;
}

}  // namespace commap::estimation
