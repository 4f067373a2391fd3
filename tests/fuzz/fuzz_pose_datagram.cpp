// libFuzzer target: the external pose datagram (hal/pose/pose_datagram.hpp) and the pose source
// that takes it. A datagram decodes to finite values with a valid covariance and re-encodes to a
// datagram that decodes the same, or is refused with a reason.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <span>

#include "hal/pose/external_pose_source.hpp"
#include "hal/pose/pose_datagram.hpp"

using namespace commap::hal;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> in(data, size);
  const DecodedPose d = decode_pose_datagram(in);
  ExternalPoseSource src(ExternalPoseConfig{d.pose.robot_id, kNanosPerSecond, true});
  const PoseDatagramError e = src.on_datagram(in, 0);
  if (e != d.error) std::abort();
  if (d.error != PoseDatagramError::kNone) return 0;
  const PoseDatagram& p = d.pose;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !(std::abs(p.yaw) <= std::numbers::pi)) std::abort();
  if (p.covariance[0] < 0 || p.covariance[3] < 0 || p.covariance[5] < 0) std::abort();
  std::array<std::uint8_t, kPoseDatagramBytes> again{};
  if (encode_pose_datagram(p, again) != PoseDatagramError::kNone) std::abort();
  const DecodedPose d2 = decode_pose_datagram(again);
  if (d2.error != PoseDatagramError::kNone || d2.pose.x != p.x || d2.pose.y != p.y ||
      d2.pose.yaw != p.yaw || d2.pose.stamp_ns != p.stamp_ns || d2.pose.robot_id != p.robot_id ||
      d2.pose.covariance != p.covariance)
    std::abort();
  if (src.counters().accepted != 1) std::abort();
  return 0;
}
