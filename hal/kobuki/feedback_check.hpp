// Plausibility of Kobuki feedback before it is used. The frame checksum is one XOR byte: two
// flips of the same bit in different bytes cancel, so on a stream with 1 % of bytes corrupted
// about 1.6 % of the frames pass it corrupted. A frame whose timestamp, encoders or gyro
// heading moved more since the last accepted frame than the base can, or whose fields are out
// of range, is refused and counted. Pure: feedback and the host's clock in, a verdict out.
#pragma once

#include <cstdint>

#include "hal/clock.hpp"
#include "hal/kobuki/feedback.hpp"

namespace commap::hal::kobuki {

struct FeedbackCheckConfig {
  double metres_per_tick = 0.000085292090497737556558;
  // The base's limits (0.7 m/s, 180 deg/s) with 15 % on top for wheel speed controller overshoot.
  double max_wheel_speed_m_s = 0.7 * 1.15;
  double max_turn_rate_deg_s = 180.0 * 1.15;
  // Counts the wheels can make in no time (quantisation). With the speed above, every step this
  // check lets through is also within estimation::OdometryConfig's bounds (1 m/s + 2 mm), so
  // the estimator never refuses a published step.
  std::int32_t tick_margin = 20;
  std::int32_t heading_margin_cdeg = 50;  // 0.5 deg: the gyro's quantisation and noise
  // A heading rate this far beyond the limit is no reading (0.01 deg/s).
  std::int32_t max_heading_rate_cdeg_s = 27000;
  // The base's timestamp may run ahead of the host's clock since the last accepted frame by at
  // most this much (frames read late in a burst, then one read on time).
  std::int32_t timestamp_slack_ms = 60;
  std::uint8_t max_battery_decivolts = 200;  // 20 V; the pack is 14.8 V nominal
  // A step longer than this (frames were lost) widens the bounds enough for a corrupted frame to
  // fit them and leave an error the next step could not undo within the estimator's bounds: such
  // a frame is held until a frame at most this much later agrees with it (then that one is
  // published, a step from the same reference) instead of published at once. 1.5 periods.
  std::int32_t gap_ms = 30;
  // This many frames refused for their timestamp, each plausible after the one before, mean the
  // base restarted its counters without a silence long enough for a resync (or the reference's
  // timestamp was the corrupted field): the newest is taken as a new reference, flagged rebase.
  int chain_to_rebase = 3;
};

enum class FeedbackVerdict : std::uint8_t {
  kAccept,        // a step from the last accepted frame: publish
  kAcceptRebase,  // a new reference: the first frame after reset(), or after a consistent chain
  kHold,          // plausible after a gap but not yet confirmed by a second frame: do not use yet
  kRefuse,        // implausible: do not use
};

enum class FeedbackFault : std::uint8_t {
  kNone,
  kTimestamp,  // did not advance, or ran ahead of the host's clock
  kEncoder,    // a wheel moved further than it can in the time
  kGyro,       // the heading turned further than the base can in the time
  kHeadingRange,  // heading outside +-180 deg, or heading rate far beyond the limit
  kBattery,    // voltage above max_battery_decivolts
};

struct FeedbackCheckCounters {
  std::uint64_t accepted = 0;  // kAccept and kAcceptRebase
  std::uint64_t held = 0;      // kHold (superseded by the frame that confirms or replaces it)
  std::uint64_t timestamp = 0, encoder = 0, gyro = 0, heading_range = 0, battery = 0;
  std::uint64_t chain_rebases = 0;
  std::uint64_t refused() const { return timestamp + encoder + gyro + heading_range + battery; }
};

class FeedbackCheck {
 public:
  explicit FeedbackCheck(const FeedbackCheckConfig& config = {}) : config_(config) {}

  // Checks a frame that carries Basic Sensor Data, read at host time `now`, against the last
  // accepted frame (and, after a gap, against the held one before it).
  FeedbackVerdict check(const Feedback& fb, Nanos now);
  // Forgets the reference (connect, resync): the next plausible frame is a new one.
  void reset();
  FeedbackFault last_fault() const { return last_fault_; }
  const FeedbackCheckCounters& counters() const { return counters_; }
  const FeedbackCheckConfig& config() const { return config_; }

 private:
  struct Sample {
    std::uint16_t timestamp_ms = 0, left = 0, right = 0;
    bool has_heading = false;
    std::int16_t heading_cdeg = 0;
    Nanos stamp = 0;
  };
  // Whether `s` may follow `from` (FeedbackFault::kNone when it may).
  FeedbackFault step_fault(const Sample& from, const Sample& s) const;
  FeedbackFault field_fault(const Feedback& fb) const;
  void count(FeedbackFault f);

  FeedbackCheckConfig config_;
  bool have_ref_ = false, have_held_ = false, have_chain_ = false;
  Sample ref_, held_, chain_;
  int chain_length_ = 0;
  FeedbackFault last_fault_ = FeedbackFault::kNone;
  FeedbackCheckCounters counters_;
};

// A short name for a fault ("timestamp", "encoder", ...).
const char* to_string(FeedbackFault f);

}  // namespace commap::hal::kobuki
