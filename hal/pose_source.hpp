// The pose source interface: where the robot is in the map frame, with covariance and time.
// Implemented by an external localiser's UDP pose datagrams (hal/pose/external_pose_source.hpp);
// dead reckoning over the base's own samples is estimation/pose/dead_reckoning.hpp.
#pragma once

#include <cstdint>
#include <optional>

#include "common/pose.hpp"
#include "hal/clock.hpp"

namespace commap::hal {

using commap::PoseEstimate;

// What a pose source reading datagrams (a localiser's, over UDP) dropped, by layer, for the
// report's `pose source:` line.
struct PoseSourceDrops {
  std::uint64_t accepted = 0;     // datagrams taken
  std::uint64_t queue_full = 0;   // dropped by the kernel, the receive queue full (SO_RXQ_OVFL)
  std::uint64_t oversize = 0;     // longer than a pose datagram (MSG_TRUNC)
  std::uint64_t malformed = 0;    // size, magic, version, flags, checksum, values
  std::uint64_t other_robot = 0;  // for another robot
  std::uint64_t out_of_order = 0; // older than the pose already held
  std::uint64_t errors = 0;       // socket errors
};

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  // The latest pose, or std::nullopt when there is none or it is older than the source's
  // maximum age at `now`. Never allocates.
  virtual std::optional<PoseEstimate> pose(Nanos now) = 0;
  // Its drops so far (a source with no datagrams of its own has none).
  virtual PoseSourceDrops drops() const { return {}; }
};

}  // namespace commap::hal
