// The pose source interface: where the robot is in the map frame, with covariance and time.
// Implemented by dead reckoning over the base's odometry (hal/pose/odometry_pose_source.hpp)
// and by an external localiser's UDP pose datagrams (hal/pose/external_pose_source.hpp).
#pragma once

#include <array>
#include <optional>

#include "hal/clock.hpp"

namespace commap::hal {

struct PoseEstimate {
  double x = 0.0;    // metres, map frame
  double y = 0.0;    // metres, map frame
  double yaw = 0.0;  // radians, counter-clockwise from the map's x axis, in (-pi, pi]
  // Upper triangle of the symmetric 3x3 covariance of (x, y, yaw), row by row:
  // xx, xy, xyaw, yy, yyaw, yawyaw (m^2, m*rad, rad^2).
  std::array<double, 6> covariance{};
  Nanos stamp = 0;  // this robot's clock time the pose refers to
};

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  // The latest pose, or std::nullopt when there is none or it is older than the source's
  // maximum age at `now`. Never allocates.
  virtual std::optional<PoseEstimate> pose(Nanos now) = 0;
};

}  // namespace commap::hal
