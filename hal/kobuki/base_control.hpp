// Velocity (v, w) to the Base Control command (speed, radius) exactly as the vendor's
// DiffDrive::velocityCommands converts it, edge cases included, and the firmware's inverse
// (commanded wheel speeds), which the emulator drives with.
#pragma once

#include "hal/kobuki/commands.hpp"

namespace commap::hal::kobuki {

inline constexpr double kTrackWidthM = 0.230;  // the vendor's "bias"

// v in m/s, w in rad/s (positive turns left). Same branches, order and double arithmetic as the
// vendor: |w| < 1e-4 is straight (radius 0, speed 1000 v); otherwise R = 1000 v / w mm, and
// |v| < 1e-4 or |R| <= 1 is a turn in place (radius 1, speed 1000 b w / 2); otherwise speed is
// the outer wheel's (R + 115) w for R > 0, (R - 115) w for R < 0. Both fields are clamped to
// int16 and truncated toward zero, so e.g. R = 1.5 mm is sent as radius 1 (a turn in place, at
// the arc's speed) and a huge R is sent as 32767 with the speed of the unclamped arc.
BaseControl base_control_from_velocity(double v, double w);

struct WheelSpeeds {
  double left_mm_s = 0.0;
  double right_mm_s = 0.0;
};
// What the base does with a Base Control command: radius 0 drives both wheels at speed;
// radius 1 turns in place with the right wheel at +speed and the left at -speed; any other
// radius R is an arc with the outer wheel at speed (the right one for R > 0, the left for R < 0).
WheelSpeeds wheel_speeds_from_base_control(const BaseControl& c);

}  // namespace commap::hal::kobuki
