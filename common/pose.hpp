// The pose of a robot in a plane, and a pose estimate with covariance and time: the one pose
// type of every layer (the base's odometry, dead reckoning, the external localiser, the
// simulator's truth), and the one angle wrapping.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace commap {

struct Pose2 {
  double x = 0.0;    // m
  double y = 0.0;    // m
  double yaw = 0.0;  // rad, counter-clockwise from the frame's x axis, in (-pi, pi]
};

// Wraps an angle into (-pi, pi]; a non-finite angle becomes 0 (it cannot be driven on).
inline double wrap_angle(double a) {
  if (!std::isfinite(a)) return 0.0;
  a = std::remainder(a, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

// A pose in the map frame with its uncertainty and the time it refers to.
struct PoseEstimate : Pose2 {
  // Upper triangle of the symmetric 3x3 covariance of (x, y, yaw), row by row:
  // xx, xy, xyaw, yy, yyaw, yawyaw (m^2, m*rad, rad^2).
  std::array<double, 6> covariance{};
  std::int64_t stamp = 0;  // ns, this robot's clock time the pose refers to
};

}  // namespace commap
