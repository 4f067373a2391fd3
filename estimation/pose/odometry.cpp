// Differential-drive odometry with gyro heading (see odometry.hpp).
#include "estimation/pose/odometry.hpp"

#include <cmath>
#include <numbers>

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

bool Odometry::gap_too_long(const OdometryReading& r) const {
  // Both clocks: the base's (the frames' own spacing) and the robot's (frames that came late from
  // a buffer are close on the first, a base clock that wrapped whole is caught by the second).
  const double base_s = std::abs(wrapping_delta(r.timestamp_ms, last_.timestamp_ms)) / 1000.0;
  const double host_s = r.stamp > last_.stamp ? static_cast<double>(r.stamp - last_.stamp) / 1e9 : 0.0;
  return base_s > config_.max_bridged_gap_s || host_s > kMaxHostSpanS;
}

bool Odometry::update(const OdometryReading& r) {
  if (r.rebase) have_reference_ = false;  // the base's counters restarted: not a step
  if (have_reference_ && gap_too_long(r)) {
    // The counters may have wrapped unseen: not a step; the pose stays where it was.
    ++unbridged_gaps_;
    have_reference_ = false;
  }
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
    double g = wrap_angle((r.gyro_heading_rad - heading_offset_) - pose_.yaw);
    // Over a step long enough to turn half a circle (a feedback gap) the gyro alone cannot say
    // how many times it wrapped; the wheels' turn, which slips but cannot wrap, picks the turn.
    // Steps of one period never get here, so a corrupted encoder cannot bend a normal step.
    if (config_.max_turn_rate_rad_s * span >= std::numbers::pi) {
      constexpr double kTwoPi = 2.0 * std::numbers::pi;
      g += kTwoPi * std::round((dtheta - g) / kTwoPi);
    }
    dtheta = g;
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
  // The chord of an arc of length ds turning dtheta (exact for a constant setpoint, which is
  // what the base holds across a gap; 1 to within 1e-6 for a period's step).
  const double half = 0.5 * dtheta;
  const double chord = std::abs(half) > 1e-9 ? ds * std::sin(half) / half : ds;
  pose_.x += chord * std::cos(mid);
  pose_.y += chord * std::sin(mid);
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
