// Tests of dead reckoning (estimation/pose/dead_reckoning.hpp): odometry placed in the map from
// the start pose, covariance growth, stale and out-of-order samples, re-anchoring, no allocation;
// and the whole chain from raw encoder samples.
#include "estimation/pose/dead_reckoning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/support/heap_tripwire.hpp"

namespace commap::estimation {
namespace {

TEST(PoseOdometry, PlacesOdometryInTheMapFromTheStartPose) {
  PoseEstimate start;
  start.x = 10.0;
  start.y = 5.0;
  start.yaw = std::numbers::pi / 2;  // the base starts facing map +y
  DeadReckoning src(DeadReckoningConfig{}, start);
  EXPECT_FALSE(src.pose(0).has_value());  // no odometry yet
  // Odometry starts wherever the base's counters were, e.g. (1, 1) facing odometry +x.
  src.update_pose({1.0, 1.0, 0.0}, 1000);
  auto p = src.pose(1000);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, 10.0, 1e-12);
  EXPECT_NEAR(p->y, 5.0, 1e-12);
  // Two metres forward in odometry is two metres along map +y.
  src.update_pose({3.0, 1.0, 0.0}, 2000);
  p = src.pose(2000);
  EXPECT_NEAR(p->x, 10.0, 1e-12);
  EXPECT_NEAR(p->y, 7.0, 1e-12);
  EXPECT_NEAR(p->yaw, std::numbers::pi / 2, 1e-12);
  // Turn left 90 degrees and go 1 m: map -x.
  src.update_pose({3.0, 1.0, std::numbers::pi / 2}, 3000);
  src.update_pose({3.0, 2.0, std::numbers::pi / 2}, 4000);
  p = src.pose(4000);
  EXPECT_NEAR(p->x, 9.0, 1e-12);
  EXPECT_NEAR(p->y, 7.0, 1e-12);
  EXPECT_NEAR(std::abs(p->yaw), std::numbers::pi, 1e-12);
  EXPECT_EQ(p->stamp, 4000);
}

TEST(PoseOdometry, CovarianceGrowsWithTravelAndTurning) {
  DeadReckoningConfig cfg;
  cfg.var_xy_per_metre = 0.01;
  cfg.var_yaw_per_radian = 0.1;
  cfg.var_yaw_per_metre = 0.001;
  PoseEstimate start;
  start.covariance = {0.5, 0, 0, 0.5, 0, 0.2};
  DeadReckoning src(cfg, start);
  src.update_pose({0, 0, 0}, 0);
  src.update_pose({3, 4, 0}, 1);  // 5 m
  auto p = src.pose(1);
  EXPECT_NEAR(p->covariance[0], 0.5 + 0.05, 1e-12);
  EXPECT_NEAR(p->covariance[3], 0.5 + 0.05, 1e-12);
  EXPECT_NEAR(p->covariance[5], 0.2 + 0.005, 1e-12);
  src.update_pose({3, 4, -1.0}, 2);  // turn 1 rad on the spot
  p = src.pose(2);
  EXPECT_NEAR(p->covariance[5], 0.2 + 0.005 + 0.1, 1e-12);
  EXPECT_NEAR(p->covariance[0], 0.55, 1e-12);
}

TEST(PoseOdometry, StaleOutOfOrderAndResetWork) {
  DeadReckoningConfig cfg;
  cfg.max_age_ns = 100;
  DeadReckoning src(cfg, PoseEstimate{});
  src.update_pose({0, 0, 0}, 1000);
  EXPECT_TRUE(src.pose(1100).has_value());
  EXPECT_FALSE(src.pose(1101).has_value());  // the base went quiet
  src.update_pose({5, 0, 0}, 900);                // older: ignored
  EXPECT_EQ(src.out_of_order(), 1u);
  src.update_pose({1, 0, 0}, 1200);
  // A localiser says we are at (20, 20) facing -y; odometry continues from there.
  PoseEstimate fix;
  fix.x = 20;
  fix.y = 20;
  fix.yaw = -std::numbers::pi / 2;
  src.reset(fix);
  src.update_pose({2, 0, 0}, 1300);
  const auto p = src.pose(1300);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, 20.0, 1e-12);
  EXPECT_NEAR(p->y, 19.0, 1e-12);
}

TEST(PoseOdometry, UpdateAndPoseDoNotAllocate) {
  DeadReckoning src(DeadReckoningConfig{}, PoseEstimate{});
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  for (int i = 0; i < 1000; ++i) {
    src.update_pose({0.01 * i, 0.0, 0.001 * i}, std::int64_t{i} * 20'000'000);
    (void)src.pose(std::int64_t{i} * 20'000'000);
  }
  EXPECT_EQ(wire.violations(), 0u);
}

TEST(PoseOdometry, RawSamplesGoThroughOdometryIntoTheMap) {
  PoseEstimate start;
  start.x = 2.0;
  start.yaw = std::numbers::pi / 2;
  DeadReckoning src(DeadReckoningConfig{}, start);
  const double ticks_per_m = 1.0 / OdometryConfig{}.metres_per_tick;
  OdometryReading r;
  r.left_ticks = 65000;  // the counters wrap during the drive
  r.right_ticks = 65000;
  r.stamp = 1000;
  ASSERT_TRUE(src.update(r));
  // 1 m straight ahead in 2 s (0.5 m/s), in 20 steps.
  for (int i = 1; i <= 20; ++i) {
    r.left_ticks = static_cast<std::uint16_t>(65000 + static_cast<int>(std::lround(i * 0.05 * ticks_per_m)));
    r.right_ticks = r.left_ticks;
    r.timestamp_ms = static_cast<std::uint16_t>(100 * i);
    r.stamp = 1000 + i * 100'000'000LL;
    ASSERT_TRUE(src.update(r)) << i;
  }
  const auto p = src.pose(r.stamp);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, 2.0, 1e-6);
  EXPECT_NEAR(p->y, 1.0, 1e-3);
  EXPECT_GT(p->covariance[0], 0.0);
  // A sample flagged rebase (the base rebooted: counters restarted) is not a step.
  r.left_ticks = r.right_ticks = 0;
  r.timestamp_ms = 0;
  r.rebase = true;
  r.stamp += 20'000'000;
  ASSERT_TRUE(src.update(r));
  EXPECT_NEAR(src.pose(r.stamp)->y, 1.0, 1e-3);
  EXPECT_EQ(src.odometry().rejected_steps(), 0u);
}

}  // namespace
}  // namespace commap::estimation
