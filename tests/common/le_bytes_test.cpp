// Tests of common/le_bytes.hpp and common/rng.hpp: the byte order of every format, the typed
// put/get, and splitmix64's published sequence.
#include "common/le_bytes.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "common/rng.hpp"

namespace commap {
namespace {

TEST(LeBytes, FixedWidthsAreLittleEndian) {
  std::uint8_t b[8] = {};
  le::put_u16(b, 0x1234);
  EXPECT_EQ(b[0], 0x34);
  EXPECT_EQ(b[1], 0x12);
  EXPECT_EQ(le::get_u16(b), 0x1234);
  le::put_u32(b, 0xA1B2C3D4u);
  EXPECT_EQ(b[0], 0xD4);
  EXPECT_EQ(b[3], 0xA1);
  EXPECT_EQ(le::get_u32(b), 0xA1B2C3D4u);
  le::put_u64(b, 0x0102030405060708ULL);
  EXPECT_EQ(b[0], 0x08);
  EXPECT_EQ(b[7], 0x01);
  EXPECT_EQ(le::get_u64(b), 0x0102030405060708ULL);
  le::put_i16(b, -2);
  EXPECT_EQ(le::get_i16(b), -2);
  le::put_f64(b, 1.0);  // 0x3FF0000000000000
  EXPECT_EQ(b[7], 0x3F);
  EXPECT_EQ(b[6], 0xF0);
  EXPECT_EQ(le::get_f64(b), 1.0);
}

TEST(LeBytes, TypedPutAndGetAgreeWithTheFixedWidths) {
  std::uint8_t a[8] = {}, b[8] = {};
  le::put<std::uint32_t>(a, 0xDEADBEEFu);
  le::put_u32(b, 0xDEADBEEFu);
  EXPECT_EQ(std::memcmp(a, b, 4), 0);
  le::put<double>(a, -3.25);
  le::put_f64(b, -3.25);
  EXPECT_EQ(std::memcmp(a, b, 8), 0);
  EXPECT_EQ(le::get<double>(a), -3.25);
  le::put<float>(a, 0.5f);
  EXPECT_EQ(le::get<float>(a), 0.5f);
  le::put<std::int32_t>(a, std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(le::get<std::int32_t>(a), std::numeric_limits<std::int32_t>::min());
  le::put<std::uint8_t>(a, 0xAB);
  EXPECT_EQ(a[0], 0xAB);
}

// The reference sequence of splitmix64 from seed 1234567 (Vigna's splitmix64.c).
TEST(SplitMix64, GivesThePublishedSequence) {
  SplitMix64 r(1234567);
  EXPECT_EQ(r.next(), 6457827717110365317ULL);
  EXPECT_EQ(r.next(), 3203168211198807973ULL);
  EXPECT_EQ(r.next(), 9817491932198370423ULL);
  EXPECT_EQ(r.next(), 4593380528125082431ULL);
  EXPECT_EQ(r.next(), 16408922859458223821ULL);
  SplitMix64 u(7);
  for (int i = 0; i < 1000; ++i) {
    const double x = u.uniform(), y = u.uniform_open();
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
    ASSERT_GT(y, 0.0);
    ASSERT_LT(y, 1.0);
  }
}

}  // namespace
}  // namespace commap
