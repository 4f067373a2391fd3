// Pose from an external localiser: takes pose datagrams (hal/pose/pose_datagram.hpp) for this
// robot and serves the newest one while it is fresh. Pure: bytes and receive times in, pose out;
// the UDP socket that feeds it is hal/pose/udp_pose_source.hpp. Never allocates.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "hal/pose/pose_datagram.hpp"
#include "hal/pose_source.hpp"

namespace commap::hal {

struct ExternalPoseConfig {
  int robot_id = 0;
  Nanos max_age = 500 * kNanosPerMilli;  // older poses are not served
  // True when the localiser stamps with this machine's CLOCK_MONOTONIC (it runs on the robot's
  // laptop): the datagram's stamp is then the pose's time. Otherwise the receive time is used.
  bool stamp_is_our_clock = true;
};

struct ExternalPoseCounters {
  std::uint64_t accepted = 0;
  std::uint64_t malformed = 0;     // size, magic, version, flags
  std::uint64_t bad_checksum = 0;
  std::uint64_t bad_values = 0;    // not finite, bad covariance
  std::uint64_t other_robot = 0;   // for another robot id
  std::uint64_t out_of_order = 0;  // older than the pose already held
};

class ExternalPoseSource final : public PoseSource {
 public:
  explicit ExternalPoseSource(const ExternalPoseConfig& config) : config_(config) {}

  // One received datagram; returns why it was refused (kNone when taken). A datagram for
  // another robot is refused with kNone as well: it is fine, just not ours (counted).
  PoseDatagramError on_datagram(std::span<const std::uint8_t> bytes, Nanos received_at);
  std::optional<PoseEstimate> pose(Nanos now) override;
  const ExternalPoseCounters& counters() const { return counters_; }

 private:
  ExternalPoseConfig config_;
  std::optional<PoseEstimate> latest_;
  ExternalPoseCounters counters_;
};

}  // namespace commap::hal
