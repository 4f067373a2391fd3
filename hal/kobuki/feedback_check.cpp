// Plausibility of Kobuki feedback (see feedback_check.hpp).
#include "hal/kobuki/feedback_check.hpp"

#include <cstdlib>

#include "common/odometry_reading.hpp"

namespace commap::hal::kobuki {

const char* to_string(FeedbackFault f) {
  switch (f) {
    case FeedbackFault::kNone: return "none";
    case FeedbackFault::kTimestamp: return "timestamp";
    case FeedbackFault::kEncoder: return "encoder";
    case FeedbackFault::kGyro: return "gyro";
    case FeedbackFault::kHeadingRange: return "heading range";
    case FeedbackFault::kBattery: return "battery";
  }
  return "?";
}

void FeedbackCheck::reset() {
  have_ref_ = have_held_ = have_chain_ = false;
  chain_length_ = 0;
}

FeedbackFault FeedbackCheck::field_fault(const Feedback& fb) const {
  if (fb.basic.battery > config_.max_battery_decivolts) return FeedbackFault::kBattery;
  if (fb.has(kFbInertialSensor)) {
    if (std::abs(fb.inertial.heading) > 18000) return FeedbackFault::kHeadingRange;
    if (std::abs(fb.inertial.heading_rate) > config_.max_heading_rate_cdeg_s) return FeedbackFault::kHeadingRange;
  }
  return FeedbackFault::kNone;
}

FeedbackFault FeedbackCheck::step_fault(const Sample& from, const Sample& s) const {
  // The base's clock must advance, and by no more than the host's clock did (plus slack): a
  // corrupted timestamp that ran ahead would otherwise widen the encoder and gyro bounds.
  const std::int32_t dt_ms = wrapping_delta(s.timestamp_ms, from.timestamp_ms);
  const Nanos host_ms = (s.stamp - from.stamp) / kNanosPerMilli;
  if (dt_ms <= 0 || dt_ms > host_ms + config_.timestamp_slack_ms) return FeedbackFault::kTimestamp;
  const double dt_s = dt_ms / 1000.0;
  const double max_ticks = config_.max_wheel_speed_m_s * dt_s / config_.metres_per_tick + config_.tick_margin;
  if (std::abs(wrapping_delta(s.left, from.left)) > max_ticks ||
      std::abs(wrapping_delta(s.right, from.right)) > max_ticks) {
    return FeedbackFault::kEncoder;
  }
  if (s.has_heading && from.has_heading) {
    std::int32_t d = static_cast<std::int32_t>(s.heading_cdeg) - from.heading_cdeg;  // +-36000
    if (d > 18000) d -= 36000;
    if (d < -18000) d += 36000;
    const double max_cdeg = config_.max_turn_rate_deg_s * 100.0 * dt_s + config_.heading_margin_cdeg;
    if (std::abs(d) > max_cdeg) return FeedbackFault::kGyro;
  }
  return FeedbackFault::kNone;
}

void FeedbackCheck::count(FeedbackFault f) {
  last_fault_ = f;
  switch (f) {
    case FeedbackFault::kNone: ++counters_.accepted; break;
    case FeedbackFault::kTimestamp: ++counters_.timestamp; break;
    case FeedbackFault::kEncoder: ++counters_.encoder; break;
    case FeedbackFault::kGyro: ++counters_.gyro; break;
    case FeedbackFault::kHeadingRange: ++counters_.heading_range; break;
    case FeedbackFault::kBattery: ++counters_.battery; break;
  }
}

FeedbackVerdict FeedbackCheck::check(const Feedback& fb, Nanos now) {
  // Out-of-range fields are garbage whatever came before: refused, and no part of any chain.
  if (const FeedbackFault f = field_fault(fb); f != FeedbackFault::kNone) {
    count(f);
    return FeedbackVerdict::kRefuse;
  }
  Sample s;
  s.timestamp_ms = fb.basic.timestamp_ms;
  s.left = fb.basic.left_encoder;
  s.right = fb.basic.right_encoder;
  s.has_heading = fb.has(kFbInertialSensor);
  s.heading_cdeg = fb.inertial.heading;
  s.stamp = now;

  if (!have_ref_) {
    // Nothing to compare with: the frame is the new reference (a corrupted one is found out by
    // the frames after it, which then form a chain).
    reset();
    have_ref_ = true;
    ref_ = s;
    count(FeedbackFault::kNone);
    return FeedbackVerdict::kAcceptRebase;
  }
  const FeedbackFault f = step_fault(ref_, s);
  if (f == FeedbackFault::kNone) {
    have_chain_ = false;
    chain_length_ = 0;
    const bool gap = wrapping_delta(s.timestamp_ms, ref_.timestamp_ms) > config_.gap_ms;
    // After a gap a second frame must agree: with it, the step from the reference is whole.
    // A held frame the next one disagrees with may be the corrupted one: that one is held instead.
    // The second frame must follow the held one closely: after two long gaps in a row the
    // bounds between them would be as wide as those that let the held frame through.
    const bool confirmed = have_held_ && wrapping_delta(s.timestamp_ms, held_.timestamp_ms) <= config_.gap_ms &&
                           step_fault(held_, s) == FeedbackFault::kNone;
    if (gap && !confirmed) {
      held_ = s;
      have_held_ = true;
      ++counters_.held;
      last_fault_ = FeedbackFault::kNone;
      return FeedbackVerdict::kHold;
    }
    have_held_ = false;
    ref_ = s;
    count(FeedbackFault::kNone);
    return FeedbackVerdict::kAccept;
  }
  // A chain is of frames whose clock does not follow the reference (the base restarted). Frames
  // refused for motion alone are not: their clock says the reference is recent, and the bounds
  // widen with time until the true frames fit again (a re-based estimator would keep whatever
  // error the reference had, in its heading for good).
  if (f == FeedbackFault::kTimestamp) {
    chain_length_ = have_chain_ && step_fault(chain_, s) == FeedbackFault::kNone ? chain_length_ + 1 : 1;
    chain_ = s;
    have_chain_ = true;
  }
  if (f == FeedbackFault::kTimestamp && chain_length_ >= config_.chain_to_rebase) {
    reset();
    have_ref_ = true;
    ref_ = s;
    ++counters_.chain_rebases;
    count(FeedbackFault::kNone);
    return FeedbackVerdict::kAcceptRebase;
  }
  count(f);
  return FeedbackVerdict::kRefuse;
}

}  // namespace commap::hal::kobuki
