// Pose datagram encode/decode: fixed layout, checksum, value checks.
#include "hal/pose/pose_datagram.hpp"

#include <cmath>
#include <numbers>

#include "common/crc32.hpp"
#include "common/le_bytes.hpp"
#include "common/pose.hpp"

namespace commap::hal {
namespace {

using le::get_f64;
using le::get_u16;
using le::get_u32;
using le::get_u64;
using le::put_f64;
using le::put_u16;
using le::put_u32;
using le::put_u64;

PoseDatagramError check_values(const PoseDatagram& p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.yaw))
    return PoseDatagramError::kNotFinite;
  for (double c : p.covariance)
    if (!std::isfinite(c)) return PoseDatagramError::kNotFinite;
  const auto& c = p.covariance;
  const double vx = c[0], vy = c[3], vt = c[5];
  if (vx < 0 || vy < 0 || vt < 0) return PoseDatagramError::kBadCovariance;
  // Every 2x2 principal minor of a covariance matrix is non-negative.
  if (c[1] * c[1] > vx * vy || c[2] * c[2] > vx * vt || c[4] * c[4] > vy * vt)
    return PoseDatagramError::kBadCovariance;
  return PoseDatagramError::kNone;
}

}  // namespace

const char* describe(PoseDatagramError e) {
  switch (e) {
    case PoseDatagramError::kNone: return "ok";
    case PoseDatagramError::kWrongSize: return "pose datagram is not 92 bytes";
    case PoseDatagramError::kBadMagic: return "bad magic (not \"CMPO\")";
    case PoseDatagramError::kBadVersion: return "unsupported pose datagram version";
    case PoseDatagramError::kBadFlags: return "reserved flags are set";
    case PoseDatagramError::kBadChecksum: return "CRC-32 mismatch";
    case PoseDatagramError::kNotFinite: return "a value is NaN or infinite";
    case PoseDatagramError::kBadCovariance: return "covariance is not a covariance matrix";
    case PoseDatagramError::kBadRobotId: return "robot id outside 0..65535";
  }
  return "unknown error";
}


PoseDatagramError encode_pose_datagram(const PoseDatagram& p,
                                       std::span<std::uint8_t, kPoseDatagramBytes> out) {
  if (p.robot_id < 0 || p.robot_id > 0xffff) return PoseDatagramError::kBadRobotId;
  if (const PoseDatagramError e = check_values(p); e != PoseDatagramError::kNone) return e;
  std::uint8_t* b = out.data();
  b[0] = 'C';
  b[1] = 'M';
  b[2] = 'P';
  b[3] = 'O';
  b[4] = kPoseDatagramVersion;
  b[5] = 0;
  put_u16(b + 6, static_cast<std::uint16_t>(p.robot_id));
  put_u64(b + 8, static_cast<std::uint64_t>(p.stamp_ns));
  put_f64(b + 16, p.x);
  put_f64(b + 24, p.y);
  put_f64(b + 32, p.yaw);
  for (std::size_t i = 0; i < 6; ++i) put_f64(b + 40 + 8 * i, p.covariance[i]);
  const std::uint32_t crc = crc32({b, 88});
  put_u32(b + 88, crc);
  return PoseDatagramError::kNone;
}

DecodedPose decode_pose_datagram(std::span<const std::uint8_t> bytes) {
  DecodedPose d;
  if (bytes.size() != kPoseDatagramBytes) {
    d.error = PoseDatagramError::kWrongSize;
    return d;
  }
  const std::uint8_t* b = bytes.data();
  if (b[0] != 'C' || b[1] != 'M' || b[2] != 'P' || b[3] != 'O') {
    d.error = PoseDatagramError::kBadMagic;
    return d;
  }
  if (b[4] != kPoseDatagramVersion) {
    d.error = PoseDatagramError::kBadVersion;
    return d;
  }
  if (b[5] != 0) {
    d.error = PoseDatagramError::kBadFlags;
    return d;
  }
  if (get_u32(b + 88) != crc32({b, 88})) {
    d.error = PoseDatagramError::kBadChecksum;
    return d;
  }
  PoseDatagram& p = d.pose;
  p.robot_id = get_u16(b + 6);
  p.stamp_ns = static_cast<std::int64_t>(get_u64(b + 8));
  p.x = get_f64(b + 16);
  p.y = get_f64(b + 24);
  p.yaw = get_f64(b + 32);
  for (std::size_t i = 0; i < 6; ++i) p.covariance[i] = get_f64(b + 40 + 8 * i);
  d.error = check_values(p);
  if (d.error == PoseDatagramError::kNone) p.yaw = wrap_angle(p.yaw);
  return d;
}

}  // namespace commap::hal
