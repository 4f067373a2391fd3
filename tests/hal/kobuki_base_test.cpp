// The Kobuki base driver against the emulator over the in-memory pipe, in virtual time:
// firmware check, setpoint rhythm, watchdog, odometry, battery and safety flags, unplug,
// a base that is off at start, injected faults, and no allocation in the loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pipe.hpp"
#include "estimation/pose/dead_reckoning.hpp"
#include "hal/kobuki/kobuki_base.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal::kobuki {
namespace {

constexpr Nanos kMs = kNanosPerMilli;

struct Rig {
  explicit Rig(const fake::KobukiEmulatorConfig& c = {}) : emu(c), pipe(emu), base(pipe) {}
  // Steps emulator and driver together; refresh > 0 re-sends (v, w) every `refresh`.
  void run(Nanos duration, double v = 0, double w = 0, Nanos refresh = 0, Nanos step = 10 * kMs) {
    const Nanos end = t + duration;
    Nanos next_refresh = t;
    while (t < end) {
      if (refresh > 0 && t >= next_refresh) { base.set_velocity(v, w, t); next_refresh += refresh; }
      emu.step(step);
      t += step;
      base.poll(t);
      track();
    }
  }
  // The base publishes raw samples; the robot's estimator (estimation/pose) integrates them.
  void track() {
    OdometryReading buf[KobukiBase::kOdometryQueue];
    const std::size_t n = base.take_odometry(buf);
    for (std::size_t i = 0; i < n; ++i) {
      odo.update(buf[i]);
      dr.update(buf[i]);
    }
  }
  const Pose2& pose() const { return odo.pose(); }
  fake::KobukiEmulator emu;
  fake::KobukiEmulatorPipe pipe;
  KobukiBase base;
  estimation::Odometry odo;
  estimation::DeadReckoning dr{estimation::DeadReckoningConfig{}, PoseEstimate{}};
  Nanos t = 0;
};

TEST(KobukiBase, ChecksFirmwareAndReadsVersions) {
  Rig r;
  r.run(100 * kMs);
  const BaseState& s = r.base.state();
  EXPECT_TRUE(s.connected);
  EXPECT_TRUE(s.streaming);
  EXPECT_EQ(s.firmware, FirmwareCheck::kOk);
  EXPECT_EQ(s.firmware_major, 1);
  EXPECT_EQ(s.firmware_minor, 2);
  EXPECT_EQ(s.hardware_patch, 4);
  ASSERT_TRUE(s.have_udid);
  EXPECT_EQ(s.udid[0], 0x1A2B3C4Du);
  EXPECT_STREQ(s.status, "");
  EXPECT_EQ(r.emu.counters().request_extras, 1u);
  EXPECT_EQ(r.emu.gpo(), kGpoDefault);
}

// A SerialPort that delivers hand-made bytes: for feedback the emulator does not send (the
// old 2-byte firmware version).
class ScriptedPort final : public SerialPort {
 public:
  void maintain(Nanos) override { status_.connected = true; }
  std::size_t read_some(std::span<std::uint8_t> buf) override {
    const std::size_t n = std::min(buf.size(), pending_.size() - pos_);
    std::copy_n(pending_.begin() + static_cast<std::ptrdiff_t>(pos_), n, buf.begin());
    pos_ += n;
    return n;
  }
  bool write_all(std::span<const std::uint8_t>) override { return true; }
  const SerialStatus& status() const override { return status_; }
  void feed(std::span<const std::uint8_t> bytes) { pending_.insert(pending_.end(), bytes.begin(), bytes.end()); }

 private:
  SerialStatus status_;
  std::vector<std::uint8_t> pending_;
  std::size_t pos_ = 0;
};

// One feedback frame with basic sensor data and a firmware version in the old 2-byte form.
FrameBuffer frame_with_old_firmware(std::uint16_t code, std::uint16_t timestamp_ms) {
  PayloadBuilder pb;
  Feedback fb;
  fb.basic.timestamp_ms = timestamp_ms;
  fb.firmware.slen = 2;
  fb.firmware.raw = code;
  EXPECT_TRUE(pb.append(kFbBasicSensorData, fb));
  EXPECT_TRUE(pb.append(kFbFirmwareVersion, fb));
  return pb.frame();
}

// The first firmwares' codes 10100 and 10101 are 1.1.0 and 1.1.1 (kobuki_core 1.4.0): driven,
// not refused as "101.0.0 unsupported". A code the vendor does not map is refused and named.
TEST(KobukiBase, AcceptsTheOldTwoByteFirmwareCodesAsTheVendorDoes) {
  const struct { std::uint16_t code; std::uint8_t minor, patch; } cases[] = {{10100, 1, 0}, {10101, 1, 1}, {123, 0, 0}};
  for (const auto& c : cases) {
    ScriptedPort port;
    KobukiBase base(port);
    Nanos t = 0;
    for (std::uint16_t k = 1; k <= 3; ++k) {
      port.feed(frame_with_old_firmware(c.code, static_cast<std::uint16_t>(20 * k)).span());
      t += 20 * kMs;
      base.poll(t);
    }
    const BaseState& s = base.state();
    EXPECT_EQ(s.firmware, FirmwareCheck::kOk) << c.code << ": " << s.status;
    EXPECT_EQ(s.firmware_major, 1) << c.code;
    EXPECT_EQ(s.firmware_minor, c.minor) << c.code;
    EXPECT_EQ(s.firmware_patch, c.patch) << c.code;
    EXPECT_STREQ(s.status, "") << c.code;
  }
  ScriptedPort port;
  KobukiBase base(port);
  port.feed(frame_with_old_firmware(456, 20).span());
  base.poll(20 * kMs);
  EXPECT_EQ(base.state().firmware, FirmwareCheck::kUnsupported);
  EXPECT_STREQ(base.state().status, "firmware version code 456 (old 2-byte form) unknown: not driving");
}

TEST(KobukiBase, RefusesToDriveOnUnsupportedFirmware) {
  fake::KobukiEmulatorConfig c;
  c.firmware_major = 2;
  c.firmware_minor = 0;
  Rig r(c);
  r.run(500 * kMs, 0.3, 0.0, 100 * kMs);
  EXPECT_EQ(r.base.state().firmware, FirmwareCheck::kUnsupported);
  EXPECT_NE(std::strstr(r.base.state().status, "firmware 2.0.0 unsupported (major must be 1)"), nullptr)
      << r.base.state().status;
  EXPECT_GT(r.emu.counters().base_controls, 10u);
  EXPECT_EQ(r.emu.base_control().speed_mm_s, 0);
  EXPECT_NEAR(r.emu.true_pose().x, 0.0, 1e-12);
}

TEST(KobukiBase, ResendsTheSetpointOncePerFeedbackFrame) {
  Rig r;
  r.run(2000 * kMs, 0.2, 0.0, 100 * kMs);
  const std::uint64_t frames = r.base.state().feedback_frames;
  EXPECT_NEAR(static_cast<double>(frames), 100.0, 1.0);  // 50 Hz for 2 s
  EXPECT_EQ(r.emu.counters().base_controls, frames);
  EXPECT_EQ(r.base.state().commands_sent, frames);
  EXPECT_EQ(r.emu.base_control().speed_mm_s, 200);
  EXPECT_EQ(r.emu.base_control().radius_mm, 0);
}

TEST(KobukiBase, WatchdogStopsTheBaseAfterHalfASecond) {
  Rig r;
  r.run(100 * kMs);
  r.base.set_velocity(0.2, 0.0, r.t);
  const Nanos set_at = r.t;
  r.run(490 * kMs);
  EXPECT_EQ(r.emu.base_control().speed_mm_s, 200);
  EXPECT_FALSE(r.base.state().watchdog_stopped);
  r.run(30 * kMs);
  EXPECT_EQ(r.emu.base_control().speed_mm_s, 0);
  EXPECT_TRUE(r.base.state().watchdog_stopped);
  EXPECT_EQ(r.base.state().watchdog_stops, 1u);
  EXPECT_EQ(r.base.effective_setpoint(set_at + 500 * kMs).speed_mm_s, 200);
  EXPECT_EQ(r.base.effective_setpoint(set_at + 500 * kMs + 1).speed_mm_s, 0);
  // A fresh setpoint drives again.
  r.base.set_velocity(0.1, 0.0, r.t);
  r.run(50 * kMs);
  EXPECT_EQ(r.emu.base_control().speed_mm_s, 100);
  EXPECT_FALSE(r.base.state().watchdog_stopped);
}

TEST(KobukiBase, WatchdogSendsZeroEvenWhenFeedbackStops) {
  Rig r;
  r.run(100 * kMs);
  r.base.set_velocity(0.2, 0.0, r.t);
  r.run(100 * kMs);
  ASSERT_EQ(r.emu.base_control().speed_mm_s, 200);
  r.emu.faults().burst_frames = 1'000'000;  // the base's frames stop reaching us
  r.run(450 * kMs);
  EXPECT_EQ(r.emu.base_control().speed_mm_s, 0);
  EXPECT_EQ(r.base.state().watchdog_stops, 1u);
  EXPECT_FALSE(r.base.state().streaming);
  EXPECT_NE(std::strstr(r.base.state().status, "no feedback from the base for"), nullptr);
}

TEST(KobukiBase, OdometryFollowsTheTruePoseAcrossEncoderWrap) {
  fake::KobukiEmulatorConfig c;
  c.start_left_ticks = 65000;
  c.start_right_ticks = 65400;
  c.start_heading_rad = 2.9;  // the gyro heading wraps at +-180 deg during the drive
  Rig r(c);
  r.run(100 * kMs);
  r.run(4000 * kMs, 0.2, 0.5, 100 * kMs);
  r.run(1000 * kMs, 0.3, -1.0, 100 * kMs);
  r.run(1000 * kMs, -0.1, 0.0, 100 * kMs);
  const auto& truth = r.emu.true_pose();
  const auto& est = r.pose();
  EXPECT_GT(std::hypot(truth.x, truth.y), 0.5);
  EXPECT_NEAR(est.x, truth.x, 0.01);
  EXPECT_NEAR(est.y, truth.y, 0.01);
  EXPECT_NEAR(wrap_angle(est.yaw - truth.yaw), 0.0, 0.002);  // gyro: 0.01 deg steps
  EXPECT_EQ(r.base.counters().malformed_subpayloads, 0u);
  // The newest raw sample is stamped with the poll that read it, and dead reckoning over the
  // same samples from the origin gives the same pose.
  const OdometryReading& sample = r.base.state().odometry;
  const auto dr = r.dr.pose(r.t);
  ASSERT_TRUE(dr.has_value());
  EXPECT_EQ(dr->x, est.x);
  EXPECT_EQ(dr->yaw, est.yaw);
  EXPECT_EQ(sample.stamp, r.base.state().last_feedback);
  EXPECT_GT(sample.stamp, r.t - 30 * kMs);
  EXPECT_EQ(r.base.state().odometry_dropped, 0u);
}

TEST(KobukiBase, AFullSampleQueueDropsTheOldestButKeepsItsRebase) {
  fake::KobukiEmulator emu;
  fake::KobukiEmulatorPipe pipe(emu);
  KobukiBase base(pipe);
  Nanos t = 0;
  for (int i = 0; i < 150; ++i) {  // 3 s of feedback at 50 Hz, nobody taking the samples
    emu.step(20 * kMs);
    t += 20 * kMs;
    base.poll(t);
  }
  const std::uint64_t published = base.state().odometry_samples;
  ASSERT_GT(published, KobukiBase::kOdometryQueue + 50);
  EXPECT_EQ(base.state().odometry_dropped, published - KobukiBase::kOdometryQueue);
  OdometryReading buf[2 * KobukiBase::kOdometryQueue];
  const std::size_t n = base.take_odometry(buf);
  ASSERT_EQ(n, KobukiBase::kOdometryQueue);
  // The first sample after connecting was flagged rebase and dropped: the flag moved on.
  EXPECT_TRUE(buf[0].rebase);
  for (std::size_t i = 1; i < n; ++i) EXPECT_FALSE(buf[i].rebase) << i;
  for (std::size_t i = 1; i < n; ++i) EXPECT_GT(buf[i].stamp, buf[i - 1].stamp) << i;
  EXPECT_EQ(buf[n - 1].stamp, base.state().odometry.stamp);
  EXPECT_EQ(base.take_odometry(buf), 0u);  // taken means gone
}

TEST(KobukiBase, ResetOdometryRestartsFromTheGivenPose) {
  Rig r;
  r.run(1000 * kMs, 0.2, 0.3, 100 * kMs);
  r.odo.reset({1.0, -1.0, 0.5});
  const auto before = r.emu.true_pose();
  r.run(1000 * kMs, 0.2, 0.0, 100 * kMs);
  const auto after = r.emu.true_pose();
  const double dtheta = wrap_angle(after.yaw - before.yaw);
  EXPECT_NEAR(wrap_angle(r.pose().yaw - (0.5 + dtheta)), 0.0, 0.002);
  EXPECT_NEAR(std::hypot(r.pose().x - 1.0, r.pose().y + 1.0),
              std::hypot(after.x - before.x, after.y - before.y), 0.01);
}

TEST(KobukiBase, BatteryAndSafetyFlags) {
  Rig r;
  r.emu.set_battery(165, 22);
  r.emu.set_bumper(0x02);
  r.emu.set_cliff(0x04);
  r.emu.set_wheel_drop(0x01);
  r.run(100 * kMs);
  const BaseState& s = r.base.state();
  EXPECT_DOUBLE_EQ(s.battery_v, 16.5);
  EXPECT_EQ(s.charging, ChargingState::kAdapterCharging);
  EXPECT_EQ(s.battery_level, BatteryLevel::kNormal);
  EXPECT_EQ(s.bumper, 0x02);
  EXPECT_EQ(s.cliff, 0x04);
  EXPECT_EQ(s.wheel_drop, 0x01);
  r.emu.set_battery(139, 0);
  r.run(40 * kMs);
  EXPECT_EQ(s.battery_level, BatteryLevel::kLow);
  EXPECT_EQ(s.charging, ChargingState::kDischarging);
  r.emu.set_battery(131, 6);
  r.run(40 * kMs);
  EXPECT_EQ(s.battery_level, BatteryLevel::kDangerous);
  EXPECT_EQ(s.charging, ChargingState::kDockingCharging);
  EXPECT_STREQ(s.status, "battery dangerously low: 13.1 V");
  EXPECT_EQ(charging_state(2), ChargingState::kDockingCharged);
  EXPECT_EQ(charging_state(18), ChargingState::kAdapterCharged);
  EXPECT_EQ(charging_state(7), ChargingState::kUnknown);
  EXPECT_EQ(battery_level(14.0, 14.0, 13.2), BatteryLevel::kLow);
  EXPECT_EQ(battery_level(13.2, 14.0, 13.2), BatteryLevel::kDangerous);
  EXPECT_EQ(battery_level(0.0, 14.0, 13.2), BatteryLevel::kUnknown);
}

TEST(KobukiBase, SurvivesUnplugAndReplug) {
  Rig r;
  r.run(1000 * kMs, 0.2, 0.0, 100 * kMs);
  r.pipe.unplug();
  r.run(500 * kMs, 0.2, 0.0, 100 * kMs);
  EXPECT_FALSE(r.base.state().connected);
  EXPECT_STREQ(r.base.state().status, "serial port down: emulator pipe: unplugged");
  // While unplugged the base keeps its last command until its own watchdog... ours cannot reach
  // it; what matters is that the driver comes back.
  r.emu.set_powered(false);  // the cable pull cut the power too
  r.emu.set_powered(true);
  const auto truth_at_replug = r.emu.true_pose();
  const auto est_at_replug = r.pose();
  r.pipe.replug();
  r.run(1000 * kMs, 0.2, 0.0, 100 * kMs);
  const BaseState& s = r.base.state();
  EXPECT_TRUE(s.connected);
  EXPECT_TRUE(s.streaming);
  EXPECT_EQ(s.firmware, FirmwareCheck::kOk);
  EXPECT_EQ(r.pipe.status().reconnects, 1u);
  EXPECT_EQ(r.base.counters().link_losses, 1u);
  EXPECT_EQ(r.base.counters().version_requests, 2u);
  // Odometry re-based: it continues from where it was, with the motion since the replug.
  const double moved_truth = r.emu.true_pose().x - truth_at_replug.x;
  EXPECT_NEAR(r.pose().x - est_at_replug.x, moved_truth, 0.01);
  EXPECT_STREQ(s.status, "");
}

// The base is switched off and on while the USB link stays up: its timestamp, encoders and
// gyro restart, and the driver must not read that as motion.
TEST(KobukiBase, BasePowerCycledWithTheLinkUp) {
  Rig r;
  r.run(1000 * kMs, 0.2, 0.3, 100 * kMs);
  r.emu.set_powered(false);
  r.run(2000 * kMs, 0.0, 0.0, 100 * kMs);
  EXPECT_FALSE(r.base.state().streaming);
  const auto truth_off = r.emu.true_pose();
  const auto est_off = r.pose();
  r.emu.set_powered(true);
  r.run(1500 * kMs, 0.2, 0.0, 100 * kMs);
  r.run(300 * kMs, 0.0, 0.0, 100 * kMs);
  const auto truth = r.emu.true_pose();
  const auto& est = r.pose();
  EXPECT_EQ(r.base.counters().resyncs, 1u);
  EXPECT_EQ(r.base.counters().version_requests, 2u);
  EXPECT_EQ(r.base.counters().link_losses, 0u);
  EXPECT_EQ(r.base.state().firmware, FirmwareCheck::kOk);
  // The motion after the reboot is added to the pose from before it, in the same direction.
  const double moved = std::hypot(truth.x - truth_off.x, truth.y - truth_off.y);
  EXPECT_GT(moved, 0.2);
  EXPECT_NEAR(std::hypot(est.x - est_off.x, est.y - est_off.y), moved, 0.01);
  EXPECT_NEAR(wrap_angle(est.yaw - est_off.yaw), wrap_angle(truth.yaw - truth_off.yaw), 0.005);
  EXPECT_NEAR(est.x, truth.x, 0.02);
  EXPECT_NEAR(est.y, truth.y, 0.02);
}

// Feedback lost for `gap` while the base holds (v, w): the frames it sends meanwhile never reach
// the host (they are dropped, as a full buffer drops them), and the driver is not polled.
void lose_feedback(Rig& r, Nanos gap) {
  for (Nanos g = 0; g < gap; g += 10 * kMs) {
    r.emu.step(10 * kMs);
    r.emu.clear_output();
    r.t += 10 * kMs;
  }
}

// A 1.5 s gap in the feedback while driving an arc at 2.5 rad/s: the base turns 3.75 rad, more
// than half a circle, unseen. The wheels cannot have wrapped in 1.5 s, so the first frame after
// it carries the whole motion (no new reference) and the odometry unwraps the gyro by the wheels.
TEST(KobukiBase, AFeedbackGapTheCountersCoverIsBridged) {
  Rig r;
  r.run(1000 * kMs, 0.2, 2.5, 100 * kMs);
  r.base.set_velocity(0.2, 2.5, r.t);
  lose_feedback(r, 1500 * kMs);
  r.run(500 * kMs, 0.2, 2.5, 100 * kMs);
  r.run(300 * kMs, 0.0, 0.0, 100 * kMs);
  const auto& truth = r.emu.true_pose();
  const auto& est = r.pose();
  EXPECT_EQ(r.base.counters().resyncs, 1u);
  EXPECT_EQ(r.base.counters().gap_rebases, 0u);
  EXPECT_EQ(r.odo.unbridged_gaps(), 0u);
  EXPECT_EQ(r.odo.rejected_steps(), 0u);
  EXPECT_NEAR(est.x, truth.x, 0.02);
  EXPECT_NEAR(est.y, truth.y, 0.02);
  EXPECT_NEAR(wrap_angle(est.yaw - truth.yaw), 0.0, 0.01);
}

// A 3 s gap while driving: beyond bridge_gap (2.5 s) the first sample after it is a new
// reference, flagged rebase, whatever its counters say; the motion of the gap is not in the pose
// (the robot's firmware marks its pose lost: firmware/README.md, "Pose lost").
TEST(KobukiBase, AFeedbackGapLongerThanTheCountersCoverIsANewReference) {
  Rig r;
  r.run(1000 * kMs, 0.4, 0.0, 100 * kMs);
  r.base.set_velocity(0.4, 0.0, r.t);
  const auto est_before = r.pose();
  lose_feedback(r, 3000 * kMs);
  r.base.poll(r.t);
  OdometryReading buf[KobukiBase::kOdometryQueue];
  std::size_t n = 0;
  for (int i = 0; i < 5 && n == 0; ++i) {
    r.emu.step(10 * kMs);
    r.t += 10 * kMs;
    r.base.poll(r.t);
    n = r.base.take_odometry(buf);
  }
  ASSERT_GT(n, 0u);
  EXPECT_TRUE(buf[0].rebase);
  EXPECT_EQ(r.base.counters().gap_rebases, 1u);
  for (std::size_t i = 0; i < n; ++i) r.odo.update(buf[i]);
  EXPECT_NEAR(r.pose().x, est_before.x, 0.02);
  EXPECT_GT(r.emu.true_pose().x - r.pose().x, 1.0);
}

TEST(KobukiBase, BaseOffAtStart) {
  Rig r;
  r.emu.set_powered(false);
  r.run(1500 * kMs, 0.2, 0.0, 100 * kMs);
  EXPECT_TRUE(r.base.state().connected);
  EXPECT_FALSE(r.base.state().streaming);
  EXPECT_EQ(r.base.state().firmware, FirmwareCheck::kPending);
  EXPECT_STREQ(r.base.state().status, "no feedback from the base yet (is it switched on?)");
  EXPECT_GE(r.base.counters().version_requests, 2u);  // asked again every second
  r.emu.set_powered(true);
  r.run(1500 * kMs, 0.2, 0.0, 100 * kMs);
  EXPECT_TRUE(r.base.state().streaming);
  EXPECT_EQ(r.base.state().firmware, FirmwareCheck::kOk);
  EXPECT_GT(r.emu.true_pose().x, 0.1);
  EXPECT_NEAR(r.pose().x, r.emu.true_pose().x, 0.01);
}

TEST(KobukiBase, KeepsGoingThroughInjectedFaults) {
  fake::KobukiEmulatorConfig c;
  c.seed = 99;
  c.faults.bit_flip_per_byte = 0.002;
  c.faults.drop_per_byte = 0.001;
  c.faults.garbage_per_frame = 0.05;
  c.faults.false_header_per_frame = 0.05;
  c.faults.burst_frames = 3;
  c.faults.split_max_chunk = 40;
  Rig r(c);
  r.run(10000 * kMs, 0.25, 0.4, 100 * kMs);
  r.run(500 * kMs, 0.0, 0.0, 100 * kMs);  // stop, so the held-back bursts have all arrived
  const auto& f = r.base.finder_counters();
  EXPECT_GT(f.checksum_errors, 20u);
  EXPECT_GT(f.skipped_bytes, 500u);
  EXPECT_GT(r.base.state().feedback_frames, 350u);
  std::printf("faults: %llu frames decoded of %llu sent, pose error %.4f m, %.4f rad, %llu odometry steps rejected\n",
              static_cast<unsigned long long>(r.base.state().feedback_frames),
              static_cast<unsigned long long>(r.emu.counters().frames_sent),
              std::hypot(r.pose().x - r.emu.true_pose().x, r.pose().y - r.emu.true_pose().y),
              std::abs(wrap_angle(r.pose().yaw - r.emu.true_pose().yaw)),
              static_cast<unsigned long long>(r.odo.rejected_steps()));
  EXPECT_EQ(r.base.state().firmware, FirmwareCheck::kOk);
  // Lost frames lose no motion (the counters are absolute); corrupted ones that passed the
  // checksum are rejected by the odometry's plausibility checks or undone by the next frame.
  EXPECT_NEAR(r.pose().x, r.emu.true_pose().x, 0.01);
  EXPECT_NEAR(r.pose().y, r.emu.true_pose().y, 0.01);
  EXPECT_NEAR(wrap_angle(r.pose().yaw - r.emu.true_pose().yaw), 0.0, 0.005);
}

TEST(KobukiBase, LoopDoesNotAllocate) {
  Rig r;
  r.run(200 * kMs, 0.2, 0.1, 100 * kMs);
  r.emu.faults().bit_flip_per_byte = 0.01;
  r.emu.faults().garbage_per_frame = 0.1;
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  r.run(2000 * kMs, 0.2, 0.1, 100 * kMs);
  r.pipe.unplug();
  r.run(600 * kMs, 0.2, 0.1, 100 * kMs);
  r.pipe.replug();
  r.run(600 * kMs, 0.2, 0.1, 100 * kMs);
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_TRUE(r.base.state().streaming);
}

}  // namespace
}  // namespace commap::hal::kobuki
