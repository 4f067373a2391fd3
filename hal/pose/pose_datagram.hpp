// The external pose datagram a localiser sends to the robot over UDP, and its pure encoder and
// decoder. 92 bytes, little-endian, IEEE-754 binary64 floats:
//   offset  size  field
//        0     4  magic "CMPO"
//        4     1  version (1)
//        5     1  flags, reserved: 0
//        6     2  robot id (u16), which robot this pose is for
//        8     8  stamp (i64, ns): the localiser's CLOCK_MONOTONIC time of the pose
//       16     8  x (m, map frame)
//       24     8  y (m, map frame)
//       32     8  yaw (rad, counter-clockwise from the map x axis)
//       40    48  covariance of (x, y, yaw), upper triangle: xx, xy, xyaw, yy, yyaw, yawyaw
//       88     4  CRC-32 of bytes 0..87 (IEEE 802.3 / zlib: reflected 0xEDB88320, init and
//                 final xor 0xFFFFFFFF)
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace commap::hal {

inline constexpr std::size_t kPoseDatagramBytes = 92;
inline constexpr std::uint8_t kPoseDatagramVersion = 1;

struct PoseDatagram {
  int robot_id = 0;
  std::int64_t stamp_ns = 0;
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  std::array<double, 6> covariance{};  // xx, xy, xyaw, yy, yyaw, yawyaw
};

enum class PoseDatagramError {
  kNone,
  kWrongSize,      // not exactly 92 bytes
  kBadMagic,
  kBadVersion,
  kBadFlags,       // reserved flags set
  kBadChecksum,
  kNotFinite,      // a NaN or infinite number
  kBadCovariance,  // negative variance, or |cov_ij|^2 > var_i * var_j
  kBadRobotId,     // encode only: id outside 0..65535
};
const char* describe(PoseDatagramError e);


// Writes the 92 bytes; returns the error (kNone on success) and writes nothing on error.
PoseDatagramError encode_pose_datagram(const PoseDatagram& p,
                                       std::span<std::uint8_t, kPoseDatagramBytes> out);

struct DecodedPose {
  PoseDatagramError error = PoseDatagramError::kNone;
  PoseDatagram pose;  // yaw normalised to (-pi, pi]
};
DecodedPose decode_pose_datagram(std::span<const std::uint8_t> bytes);

}  // namespace commap::hal
