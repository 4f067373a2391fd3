// What the base's odometry hands to the dead-reckoning pose source: the integrated pose in the
// odometry frame (wheel encoders with the gyro heading) and the clock time of that feedback.
#pragma once

#include "hal/clock.hpp"

namespace commap::hal {

struct OdometrySample {
  double x = 0.0;    // metres, odometry frame (origin where the base started)
  double y = 0.0;    // metres
  double yaw = 0.0;  // radians, counter-clockwise
  Nanos stamp = 0;   // clock time of the feedback this pose was integrated from
};

}  // namespace commap::hal
