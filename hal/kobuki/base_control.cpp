// Base Control conversions (see base_control.hpp).
#include "hal/kobuki/base_control.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace commap::hal::kobuki {
namespace {

// The vendor's bound(): clamp to int16, then truncate toward zero. NaN is sent as 0.
std::int16_t bound(double value) {
  if (std::isnan(value)) return 0;
  if (value > std::numeric_limits<std::int16_t>::max()) return std::numeric_limits<std::int16_t>::max();
  if (value < std::numeric_limits<std::int16_t>::min()) return std::numeric_limits<std::int16_t>::min();
  return static_cast<std::int16_t>(value);
}

}  // namespace

BaseControl base_control_from_velocity(double v, double w) {
  constexpr double kEpsilon = 0.0001;
  double speed = 0.0;
  double radius = 0.0;
  if (std::abs(w) < kEpsilon) {
    speed = 1000.0 * v;
  } else {
    radius = v * 1000.0 / w;
    if (std::abs(v) < kEpsilon || std::abs(radius) <= 1.0) {
      speed = 1000.0 * kTrackWidthM * w / 2.0;
      radius = 1.0;
    } else if (radius > 0.0) {
      speed = (radius + 1000.0 * kTrackWidthM / 2.0) * w;
    } else {
      speed = (radius - 1000.0 * kTrackWidthM / 2.0) * w;
    }
  }
  return {bound(speed), bound(radius)};
}

WheelSpeeds wheel_speeds_from_base_control(const BaseControl& c) {
  const double speed = c.speed_mm_s;
  const double half = 1000.0 * kTrackWidthM / 2.0;
  if (c.radius_mm == 0) return {speed, speed};
  if (c.radius_mm == 1) return {-speed, speed};
  const double r = c.radius_mm;
  // The outer wheel runs at speed; the inner one at speed scaled by its radius of turn.
  const double w = r > 0 ? speed / (r + half) : speed / (r - half);
  return {(r - half) * w, (r + half) * w};
}

}  // namespace commap::hal::kobuki
