// The pure odometry: wrapping encoder deltas, differential drive, gyro heading with its offset,
// reset, and the plausibility checks that absorb corrupted readings.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "estimation/pose/odometry.hpp"

namespace commap::estimation {
namespace {

constexpr double kTick = 0.000085292090497737556558;

TEST(Odometry, WrappingDelta) {
  EXPECT_EQ(wrapping_delta(5, 65530), 11);
  EXPECT_EQ(wrapping_delta(65530, 5), -11);
  EXPECT_EQ(wrapping_delta(100, 100), 0);
  EXPECT_EQ(wrapping_delta(0, 32768), -32768);
}

TEST(Odometry, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.5 - 4 * std::numbers::pi), 0.5, 1e-12);
}

// Drives straight through the 65535 -> 0 wrap of both encoders, without a gyro.
TEST(Odometry, StraightAcrossEncoderWrap) {
  Odometry odo;
  std::uint16_t l = 65000, r = 65000, t = 65500;
  odo.update({l, r, t, false, 0.0});
  for (int i = 0; i < 100; ++i) {  // 100 steps of 100 ticks at 20 ms: 0.43 m/s
    l = static_cast<std::uint16_t>(l + 100);
    r = static_cast<std::uint16_t>(r + 100);
    t = static_cast<std::uint16_t>(t + 20);
    ASSERT_TRUE(odo.update({l, r, t, false, 0.0}));
  }
  EXPECT_NEAR(odo.pose().x, 10000 * kTick, 1e-9);
  EXPECT_NEAR(odo.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(odo.linear_velocity(), 100 * kTick / 0.02, 1e-9);
}

TEST(Odometry, BackwardsAcrossWrap) {
  Odometry odo;
  odo.update({10, 10, 0, false, 0.0});
  ASSERT_TRUE(odo.update({65526, 65526, 20, false, 0.0}));  // -20 ticks
  EXPECT_NEAR(odo.pose().x, -20 * kTick, 1e-12);
}

TEST(Odometry, EncoderHeadingTurnsInPlace) {
  Odometry odo;
  std::uint16_t l = 0, r = 0, t = 0;
  odo.update({l, r, t, false, 0.0});
  // About a quarter turn left: 50 steps of 42 ticks each way.
  for (int i = 0; i < 50; ++i) {
    l = static_cast<std::uint16_t>(l - 42);
    r = static_cast<std::uint16_t>(r + 42);
    t = static_cast<std::uint16_t>(t + 20);
    ASSERT_TRUE(odo.update({l, r, t, false, 0.0}));
  }
  EXPECT_NEAR(odo.pose().yaw, 2 * 42 * 50 * kTick / 0.230, 1e-9);
  EXPECT_NEAR(odo.pose().yaw, std::numbers::pi / 2, 0.02);
  EXPECT_NEAR(odo.pose().x, 0.0, 1e-9);
}

TEST(Odometry, GyroHeadingUsesOffsetAndDrivesAnArc) {
  Odometry odo;
  const double offset = 2.5;  // the gyro's heading at power-up is arbitrary
  std::uint16_t l = 0, r = 0, t = 0;
  odo.update({l, r, t, true, offset});
  EXPECT_NEAR(odo.pose().yaw, 0.0, 1e-12);
  // Straight 100 ticks per step while the gyro says we turn 0.01 rad per step.
  for (int i = 1; i <= 100; ++i) {
    l = static_cast<std::uint16_t>(l + 100);
    r = static_cast<std::uint16_t>(r + 100);
    t = static_cast<std::uint16_t>(t + 20);
    ASSERT_TRUE(odo.update({l, r, t, true, wrap_angle(offset + 0.01 * i)}));
  }
  EXPECT_NEAR(odo.pose().yaw, 1.0, 1e-9);
  // The path is a circle arc of length 0.853 m and radius 0.853 m (mid-point integration).
  const double len = 10000 * kTick;
  EXPECT_NEAR(odo.pose().x, len * std::sin(1.0) / 1.0, 1e-4);
  EXPECT_NEAR(odo.pose().y, len * (1 - std::cos(1.0)) / 1.0, 1e-4);
}

TEST(Odometry, ResetTakesANewHeadingOffset) {
  Odometry odo;
  odo.update({0, 0, 0, true, 1.0});
  ASSERT_TRUE(odo.update({0, 0, 200, true, 1.2}));
  EXPECT_NEAR(odo.pose().yaw, 0.2, 1e-12);
  odo.reset();
  EXPECT_EQ(odo.pose().yaw, 0.0);
  ASSERT_TRUE(odo.update({0, 0, 400, true, 1.25}));
  EXPECT_NEAR(odo.pose().yaw, 0.05, 1e-12);  // relative to the heading at reset, not at start
  odo.reset({1.0, 2.0, 3.0});
  ASSERT_TRUE(odo.update({0, 0, 600, true, 1.25}));
  EXPECT_NEAR(odo.pose().yaw, 3.0, 1e-12);
  EXPECT_EQ(odo.pose().x, 1.0);
}

TEST(Odometry, CorruptedEncoderIsRejectedAndHealed) {
  Odometry odo;
  odo.update({1000, 1000, 0, false, 0.0});
  ASSERT_TRUE(odo.update({1100, 1100, 20, false, 0.0}));
  // A high bit flipped in the left encoder: 4096 ticks in 20 ms (17 m/s) is rejected.
  EXPECT_FALSE(odo.update({static_cast<std::uint16_t>(1200 ^ 0x1000), 1200, 40, false, 0.0}));
  EXPECT_EQ(odo.rejected_steps(), 1u);
  ASSERT_TRUE(odo.update({1300, 1300, 60, false, 0.0}));
  EXPECT_NEAR(odo.pose().x, 300 * kTick, 1e-12);  // the next good reading carries the whole way
  EXPECT_NEAR(odo.pose().yaw, 0.0, 1e-12);
}

TEST(Odometry, CorruptedGyroIsRejected) {
  Odometry odo;
  odo.update({0, 0, 0, true, 0.0});
  EXPECT_FALSE(odo.update({0, 0, 20, true, 1.5}));  // 75 rad/s
  ASSERT_TRUE(odo.update({0, 0, 40, true, 0.01}));
  EXPECT_NEAR(odo.pose().yaw, 0.01, 1e-12);
}

TEST(Odometry, CorruptedReferenceIsReplacedAfterRepeatedRejections) {
  Odometry odo;
  odo.update({static_cast<std::uint16_t>(0x8000), 0, 0, false, 0.0});  // corrupted first reading
  int rejected = 0;
  for (int i = 1; i <= 10; ++i) {
    if (!odo.update({0, 0, static_cast<std::uint16_t>(20 * i), false, 0.0})) ++rejected;
  }
  EXPECT_EQ(rejected, 5);
  EXPECT_EQ(odo.forced_rebases(), 1u);
  EXPECT_NEAR(odo.pose().x, 0.0, 1e-12);
}

TEST(Odometry, RebaseKeepsThePoseAcrossAPowerCycle) {
  Odometry odo;
  odo.update({0, 0, 0, true, 0.3});
  ASSERT_TRUE(odo.update({100, 100, 20, true, 0.3}));
  const double x = odo.pose().x;
  odo.rebase();
  // The base restarted: counters and gyro start from new values.
  odo.update({30000, 30000, 5, true, -1.0});
  EXPECT_EQ(odo.pose().x, x);
  EXPECT_NEAR(odo.pose().yaw, 0.0, 1e-12);
  ASSERT_TRUE(odo.update({30100, 30100, 25, true, -0.99}));
  EXPECT_NEAR(odo.pose().x, x + 100 * kTick, 1e-6);
  EXPECT_NEAR(odo.pose().yaw, 0.01, 1e-12);
}

// One step across a 1.5 s feedback gap, turning in place at 2.5 rad/s: 3.75 rad, more than half a
// circle, so the gyro heading's change alone reads -2.53 rad. The wheels' turn (which cannot wrap
// in 1.5 s) picks the gyro's true turn, and the heading stays the gyro's, not the wheels'.
TEST(Odometry, AGapLongerThanHalfATurnIsUnwrappedByTheWheels) {
  Odometry odo;
  const double turn = 3.75;
  // Wheel ticks for the turn, 8 % short (slip): the gyro is still the one that is read.
  const auto ticks = static_cast<std::int32_t>(std::lround(0.92 * turn * 0.230 / 2.0 / kTick));
  odo.update({1000, 1000, 100, true, 0.2});
  ASSERT_TRUE(odo.update({static_cast<std::uint16_t>(1000 - ticks), static_cast<std::uint16_t>(1000 + ticks), 1600,
                          true, wrap_angle(0.2 + turn)}));
  EXPECT_NEAR(wrap_angle(odo.pose().yaw - turn), 0.0, 1e-9);
  EXPECT_NEAR(odo.angular_velocity(), turn / 1.5, 1e-9);
  EXPECT_EQ(odo.unbridged_gaps(), 0u);
}

// An arc across a 2 s gap (0.4 m/s, 0.6 rad/s, a constant setpoint): the step lands on the arc,
// not on the tangent at its middle.
TEST(Odometry, AnArcAcrossAGapEndsOnTheArc) {
  Odometry odo;
  const double v = 0.4, w = 0.6, t = 2.0, b = 0.230;
  const double dl = (v - w * b / 2) * t, dr = (v + w * b / 2) * t;
  odo.update({0, 0, 0, true, 0.0});
  ASSERT_TRUE(odo.update({static_cast<std::uint16_t>(std::lround(dl / kTick)),
                          static_cast<std::uint16_t>(std::lround(dr / kTick)), 2000, true, w * t}));
  const double r = v / w;
  EXPECT_NEAR(odo.pose().x, r * std::sin(w * t), 1e-4);
  EXPECT_NEAR(odo.pose().y, r * (1 - std::cos(w * t)), 1e-4);
}

// A step longer than the counters can be read across (2.5 s: a wheel at 1 m/s covers 2.5 of the
// 2.79 m that 16 bits hold) is no step: a new reference, counted; the pose stays. So is a step
// whose base clock reads short while the robot's clock says 40 s passed (the base's clock wrapped).
TEST(Odometry, AGapTheCountersCannotCoverIsANewReference) {
  Odometry odo;
  odo.update({0, 0, 0, true, 0.0, false, 0});
  ASSERT_TRUE(odo.update({100, 100, 20, true, 0.0, false, 20'000'000}));
  const double x = odo.pose().x;
  // 3 s later the wheels read 100 ticks further: they could as well have gone 65636.
  EXPECT_TRUE(odo.update({200, 200, 3020, true, 0.5, false, 3'020'000'000}));
  EXPECT_EQ(odo.unbridged_gaps(), 1u);
  EXPECT_EQ(odo.pose().x, x);
  EXPECT_NEAR(odo.pose().yaw, 0.0, 1e-12);
  // The next step is one from the new reference.
  ASSERT_TRUE(odo.update({300, 300, 3040, true, 0.51, false, 3'040'000'000}));
  EXPECT_NEAR(odo.pose().x, x + 100 * kTick, 1e-6);
  EXPECT_NEAR(odo.pose().yaw, 0.01, 1e-9);
  // 40 s on the robot's clock, 464 ms on the base's (65536 + 464 ms): not a step either.
  EXPECT_TRUE(odo.update({310, 310, 3504, true, 0.51, false, 43'040'000'000}));
  EXPECT_EQ(odo.unbridged_gaps(), 2u);
  EXPECT_NEAR(odo.pose().x, x + 100 * kTick, 1e-6);
}

}  // namespace
}  // namespace commap::estimation
