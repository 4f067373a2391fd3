// The pose source interface: where the robot is in the map frame, with covariance and time.
// Implemented by an external localiser's UDP pose datagrams (hal/pose/external_pose_source.hpp);
// dead reckoning over the base's own samples is estimation/pose/dead_reckoning.hpp.
#pragma once

#include <optional>

#include "common/pose.hpp"
#include "hal/clock.hpp"

namespace commap::hal {

using commap::PoseEstimate;

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  // The latest pose, or std::nullopt when there is none or it is older than the source's
  // maximum age at `now`. Never allocates.
  virtual std::optional<PoseEstimate> pose(Nanos now) = 0;
};

}  // namespace commap::hal
