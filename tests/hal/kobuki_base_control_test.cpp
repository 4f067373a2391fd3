// Velocity to Base Control, case by case against the vendor's DiffDrive::velocityCommands
// (expected values worked out by hand from its code), and the firmware's inverse.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hal/kobuki/base_control.hpp"

namespace commap::hal::kobuki {
namespace {

void expect_command(double v, double w, int speed, int radius) {
  const BaseControl c = base_control_from_velocity(v, w);
  EXPECT_EQ(c.speed_mm_s, speed) << "v " << v << " w " << w;
  EXPECT_EQ(c.radius_mm, radius) << "v " << v << " w " << w;
}

TEST(KobukiBaseControl, Straight) {
  expect_command(0.0, 0.0, 0, 0);
  expect_command(0.3, 0.0, 300, 0);
  expect_command(-0.2, 0.0, -200, 0);
  expect_command(0.3, 0.00005, 300, 0);   // |w| < 1e-4 counts as straight
  expect_command(0.3, -0.00009, 300, 0);
  expect_command(0.0123, 0.0, 12, 0);     // truncated toward zero
  expect_command(-0.0129, 0.0, -12, 0);
}

TEST(KobukiBaseControl, TurnInPlace) {
  expect_command(0.0, 1.0, 115, 1);       // 1000 * 0.23 * 1 / 2
  expect_command(0.0, -1.0, -115, 1);     // the sign lives in speed, radius stays 1
  expect_command(0.00005, 2.0, 230, 1);   // |v| < 1e-4
  expect_command(0.001, 1.0, 115, 1);     // R = 1 mm: |R| <= 1
  expect_command(-0.001, 1.0, 115, 1);    // R = -1 mm
  expect_command(0.0, 0.0001, 0, 1);      // |w| = 1e-4 is not straight; speed 0.0115 truncates
}

TEST(KobukiBaseControl, Arcs) {
  expect_command(0.2, 1.0, 315, 200);     // R = 200: outer (right) wheel (200 + 115) * 1
  expect_command(0.2, -1.0, 315, -200);   // R = -200: outer (left) wheel (-200 - 115) * -1
  expect_command(-0.2, 1.0, -315, -200);  // reversing while turning left
  expect_command(-0.2, -1.0, -315, 200);
  expect_command(0.1, 0.3, 134, 333);     // R = 333.3, speed 134.5, both truncated
}

TEST(KobukiBaseControl, VendorEdgeCases) {
  // R = 1.5 mm is an arc for the vendor (|R| > 1), but the radius truncates to 1, so the base
  // turns in place at the arc's outer-wheel speed (1.5 + 115) * 1.
  expect_command(0.0015, 1.0, 116, 1);
  // R = -1.5 mm truncates to -1: an arc of radius -1 mm with speed (-1.5 - 115) * 1.
  expect_command(-0.0015, 1.0, -116, -1);
  // A huge radius clamps to 32767 while the speed is that of the unclamped arc.
  expect_command(0.5, 0.0002, 500, 32767);
  expect_command(-0.5, 0.0002, -500, -32768);
  // Speeds clamp to int16.
  expect_command(40.0, 0.0, 32767, 0);
  expect_command(-40.0, 0.0, -32768, 0);
  expect_command(0.0, 400.0, 32767, 1);
}

TEST(KobukiBaseControl, NotANumberStops) {
  // The vendor's bound() is undefined for NaN; here NaN is sent as 0.
  expect_command(std::numeric_limits<double>::quiet_NaN(), 0.0, 0, 0);
  const BaseControl c = base_control_from_velocity(0.2, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(c.speed_mm_s, 0);
}

TEST(KobukiBaseControl, FirmwareInverse) {
  WheelSpeeds s = wheel_speeds_from_base_control({300, 0});
  EXPECT_DOUBLE_EQ(s.left_mm_s, 300);
  EXPECT_DOUBLE_EQ(s.right_mm_s, 300);
  s = wheel_speeds_from_base_control({115, 1});
  EXPECT_DOUBLE_EQ(s.left_mm_s, -115);
  EXPECT_DOUBLE_EQ(s.right_mm_s, 115);
  s = wheel_speeds_from_base_control({315, 200});  // left turn: right wheel outer
  EXPECT_DOUBLE_EQ(s.right_mm_s, 315);
  EXPECT_DOUBLE_EQ(s.left_mm_s, 85);
  s = wheel_speeds_from_base_control({315, -200});  // right turn: left wheel outer
  EXPECT_DOUBLE_EQ(s.left_mm_s, 315);
  EXPECT_DOUBLE_EQ(s.right_mm_s, 85);
}

TEST(KobukiBaseControl, RoundTripRecoversVelocity) {
  for (double v : {-0.5, -0.2, 0.0, 0.05, 0.3, 0.7}) {
    for (double w : {-2.0, -0.5, 0.0, 0.3, 1.0, 3.0}) {
      const WheelSpeeds s = wheel_speeds_from_base_control(base_control_from_velocity(v, w));
      const double v2 = (s.left_mm_s + s.right_mm_s) / 2000.0;
      const double w2 = (s.right_mm_s - s.left_mm_s) / (1000.0 * kTrackWidthM);
      // Truncation to whole mm and mm/s costs at most a few mm/s.
      EXPECT_NEAR(v2, v, 0.004) << v << " " << w;
      EXPECT_NEAR(w2, w, 0.02) << v << " " << w;
    }
  }
}

}  // namespace
}  // namespace commap::hal::kobuki
