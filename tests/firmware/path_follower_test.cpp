// The path follower drives a unicycle along a path to its goal, turning in place first.
#include "firmware/drive/path_follower.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace commap::firmware {
namespace {

// Integrates the unicycle for `seconds` at 50 Hz; returns true when the follower said arrived.
bool drive(PathFollower& f, Pose2& p, double seconds, double* max_v = nullptr) {
  const double dt = 0.02;
  for (int i = 0; i < static_cast<int>(seconds / dt); ++i) {
    const Command c = f.update(p, dt);
    if (c.arrived) return true;
    if (max_v != nullptr) *max_v = std::max(*max_v, c.v);
    p.x += c.v * std::cos(p.yaw) * dt;
    p.y += c.v * std::sin(p.yaw) * dt;
    p.yaw = wrap_angle(p.yaw + c.w * dt);
  }
  return false;
}

TEST(PathFollower, ReachesTheGoalOfAnLShapedPath) {
  planning::Path path;
  (void)path.waypoints.push_back({0, 0});
  (void)path.waypoints.push_back({5, 0});
  (void)path.waypoints.push_back({5, 5});
  PathFollower f;
  f.start(path);
  Pose2 p{0, 0, M_PI};  // facing away: it must turn first
  double max_v = 0;
  ASSERT_TRUE(drive(f, p, 60.0, &max_v));
  EXPECT_LT(std::hypot(p.x - 5, p.y - 5), 0.45);
  EXPECT_LE(max_v, 0.45 + 1e-9);
  EXPECT_GT(max_v, 0.4);
  EXPECT_FALSE(f.active());
  // An arrived follower commands nothing.
  const Command c = f.update(p, 0.02);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.w, 0.0);
}

TEST(PathFollower, TurnsInPlaceBeforeDriving) {
  planning::Path path;
  (void)path.waypoints.push_back({0, 0});
  (void)path.waypoints.push_back({-3, 0});
  PathFollower f;
  f.start(path);
  const Command c = f.update({0, 0, 0}, 0.02);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_GT(std::fabs(c.w), 1.0);
}

TEST(PathFollower, RemainingDistanceShrinks) {
  planning::Path path;
  (void)path.waypoints.push_back({0, 0});
  (void)path.waypoints.push_back({10, 0});
  PathFollower f;
  f.start(path);
  Pose2 p{0, 0, 0};
  EXPECT_NEAR(f.remaining_m(p), 10.0, 1e-9);
  (void)drive(f, p, 5.0);
  EXPECT_LT(f.remaining_m(p), 8.5);
}

}  // namespace
}  // namespace commap::firmware
