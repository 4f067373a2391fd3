// External pose source: decode, filter, keep the newest.
#include "hal/pose/external_pose_source.hpp"

namespace commap::hal {

PoseDatagramError ExternalPoseSource::on_datagram(std::span<const std::uint8_t> bytes,
                                                  Nanos received_at) {
  const DecodedPose d = decode_pose_datagram(bytes);
  switch (d.error) {
    case PoseDatagramError::kNone: break;
    case PoseDatagramError::kBadChecksum: ++counters_.bad_checksum; return d.error;
    case PoseDatagramError::kNotFinite:
    case PoseDatagramError::kBadCovariance: ++counters_.bad_values; return d.error;
    default: ++counters_.malformed; return d.error;
  }
  if (d.pose.robot_id != config_.robot_id) {
    ++counters_.other_robot;
    return PoseDatagramError::kNone;
  }
  const Nanos stamp = config_.stamp_is_our_clock ? d.pose.stamp_ns : received_at;
  if (latest_ && stamp < latest_->stamp) {
    ++counters_.out_of_order;
    return PoseDatagramError::kNone;
  }
  PoseEstimate e;
  e.x = d.pose.x;
  e.y = d.pose.y;
  e.yaw = d.pose.yaw;
  e.covariance = d.pose.covariance;
  e.stamp = stamp;
  latest_ = e;
  ++counters_.accepted;
  return PoseDatagramError::kNone;
}

std::optional<PoseEstimate> ExternalPoseSource::pose(Nanos now) {
  if (!latest_ || now - latest_->stamp > config_.max_age) return std::nullopt;
  return latest_;
}

}  // namespace commap::hal
