// One raw odometry sample of a differential-drive base, as the motor base publishes it and the
// dead-reckoning estimator (estimation/pose/) consumes it: wrapping 16-bit wheel encoders, the
// base's own timestamp, and its absolute gyro heading when it has one.
#pragma once

#include <cstdint>

namespace commap {

struct OdometryReading {
  std::uint16_t left_ticks = 0;
  std::uint16_t right_ticks = 0;
  std::uint16_t timestamp_ms = 0;  // the base's own wrapping millisecond clock
  bool has_gyro = false;
  double gyro_heading_rad = 0.0;   // absolute since the base's power-up; cannot be reset
  // The counters may have restarted (a reconnect, or the base was power cycled): the estimator
  // must take this sample as a new reference instead of a step.
  bool rebase = false;
  std::int64_t stamp = 0;          // ns, the robot's clock time the sample was read
};

// The signed difference of two wrapping 16-bit counters (survives wrap-around).
inline std::int32_t wrapping_delta(std::uint16_t current, std::uint16_t previous) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(current - previous));
}

}  // namespace commap
