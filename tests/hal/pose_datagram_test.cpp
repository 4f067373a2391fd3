// The external pose datagram: the documented byte layout, CRC-32, round trip and every
// refusal.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <string_view>

#include "common/crc32.hpp"
#include "hal/pose/pose_datagram.hpp"

namespace commap::hal {
namespace {

PoseDatagram sample() {
  PoseDatagram p;
  p.robot_id = 0x0203;
  p.stamp_ns = 0x0102030405060708LL;
  p.x = 12.5;
  p.y = -3.25;
  p.yaw = 1.0;
  p.covariance = {0.04, 0.001, 0.0, 0.05, 0.0, 0.01};
  return p;
}

double f64_at(const std::array<std::uint8_t, kPoseDatagramBytes>& b, std::size_t off) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[off + i]) << (8 * i);
  return std::bit_cast<double>(v);
}

TEST(PoseDatagram, Crc32IsTheIeeeOne) {
  const std::string_view check = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}),
            0xCBF43926u);
}

TEST(PoseDatagram, LayoutIsAsDocumented) {
  std::array<std::uint8_t, kPoseDatagramBytes> b{};
  ASSERT_EQ(encode_pose_datagram(sample(), b), PoseDatagramError::kNone);
  EXPECT_EQ(std::string_view(reinterpret_cast<const char*>(b.data()), 4), "CMPO");
  EXPECT_EQ(b[4], 1);
  EXPECT_EQ(b[5], 0);
  EXPECT_EQ(b[6], 0x03);
  EXPECT_EQ(b[7], 0x02);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(b[8 + i], 8 - i);  // little-endian stamp
  EXPECT_EQ(f64_at(b, 16), 12.5);
  EXPECT_EQ(f64_at(b, 24), -3.25);
  EXPECT_EQ(f64_at(b, 32), 1.0);
  EXPECT_EQ(f64_at(b, 40), 0.04);
  EXPECT_EQ(f64_at(b, 48), 0.001);
  EXPECT_EQ(f64_at(b, 64), 0.05);
  EXPECT_EQ(f64_at(b, 80), 0.01);
  const std::uint32_t crc = crc32({b.data(), 88});
  EXPECT_EQ(b[88] | b[89] << 8 | b[90] << 16 | static_cast<std::uint32_t>(b[91]) << 24, crc);
}

TEST(PoseDatagram, RoundTripsAndNormalisesYaw) {
  PoseDatagram p = sample();
  p.yaw = 3.0 * std::numbers::pi / 2.0;  // 270 degrees is -90 degrees
  std::array<std::uint8_t, kPoseDatagramBytes> b{};
  ASSERT_EQ(encode_pose_datagram(p, b), PoseDatagramError::kNone);
  const DecodedPose d = decode_pose_datagram(b);
  ASSERT_EQ(d.error, PoseDatagramError::kNone);
  EXPECT_EQ(d.pose.robot_id, p.robot_id);
  EXPECT_EQ(d.pose.stamp_ns, p.stamp_ns);
  EXPECT_EQ(d.pose.x, p.x);
  EXPECT_EQ(d.pose.y, p.y);
  EXPECT_NEAR(d.pose.yaw, -std::numbers::pi / 2.0, 1e-12);
  EXPECT_EQ(d.pose.covariance, p.covariance);
}

TEST(PoseDatagram, EveryCorruptionIsRefused) {
  std::array<std::uint8_t, kPoseDatagramBytes> good{};
  ASSERT_EQ(encode_pose_datagram(sample(), good), PoseDatagramError::kNone);
  EXPECT_EQ(decode_pose_datagram(std::span<const std::uint8_t>(good).first(91)).error,
            PoseDatagramError::kWrongSize);
  // Any single flipped bit is caught: by a field check or by the CRC.
  for (std::size_t byte = 0; byte < kPoseDatagramBytes; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto b = good;
      b[byte] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_NE(decode_pose_datagram(b).error, PoseDatagramError::kNone) << byte << ":" << bit;
    }
  }
  auto b = good;
  b[0] = 'X';
  EXPECT_EQ(decode_pose_datagram(b).error, PoseDatagramError::kBadMagic);
  b = good;
  b[4] = 2;
  EXPECT_EQ(decode_pose_datagram(b).error, PoseDatagramError::kBadVersion);
  b = good;
  b[5] = 1;
  EXPECT_EQ(decode_pose_datagram(b).error, PoseDatagramError::kBadFlags);
  b = good;
  b[20] ^= 1;
  EXPECT_EQ(decode_pose_datagram(b).error, PoseDatagramError::kBadChecksum);
}

TEST(PoseDatagram, BadValuesAreRefusedEvenWithAGoodChecksum) {
  std::array<std::uint8_t, kPoseDatagramBytes> b{};
  PoseDatagram p = sample();
  p.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(encode_pose_datagram(p, b), PoseDatagramError::kNotFinite);
  p = sample();
  p.covariance[3] = -0.1;
  EXPECT_EQ(encode_pose_datagram(p, b), PoseDatagramError::kBadCovariance);
  p = sample();
  p.covariance[1] = 1.0;  // |xy| beyond sqrt(xx * yy)
  EXPECT_EQ(encode_pose_datagram(p, b), PoseDatagramError::kBadCovariance);
  p = sample();
  p.robot_id = 70000;
  EXPECT_EQ(encode_pose_datagram(p, b), PoseDatagramError::kBadRobotId);

  // A NaN written by a foreign encoder with a valid CRC.
  ASSERT_EQ(encode_pose_datagram(sample(), b), PoseDatagramError::kNone);
  const double nan = std::numeric_limits<double>::infinity();
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(nan);
  for (int i = 0; i < 8; ++i) b[24 + i] = static_cast<std::uint8_t>(bits >> (8 * i));
  const std::uint32_t crc = crc32({b.data(), 88});
  for (int i = 0; i < 4; ++i) b[88 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  EXPECT_EQ(decode_pose_datagram(b).error, PoseDatagramError::kNotFinite);
}

}  // namespace
}  // namespace commap::hal
