// The plausibility check of Kobuki feedback: each refusal on hand-made frames, a long clean
// stream from the emulator never refused, and a stream with 1 % of its bytes corrupted run
// through KobukiBase, whose published samples are compared with the emulator's true counters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

#include "common/odometry_reading.hpp"
#include "estimation/pose/dead_reckoning.hpp"
#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pipe.hpp"
#include "hal/kobuki/feedback_check.hpp"
#include "hal/kobuki/kobuki_base.hpp"

namespace commap::hal::kobuki {
namespace {

constexpr Nanos kMs = kNanosPerMilli;

Feedback frame(std::uint16_t ts, std::uint16_t left, std::uint16_t right, std::int16_t heading = 0) {
  Feedback fb;
  fb.present = (1u << kFbBasicSensorData) | (1u << kFbInertialSensor);
  fb.basic.timestamp_ms = ts;
  fb.basic.left_encoder = left;
  fb.basic.right_encoder = right;
  fb.basic.battery = 160;
  fb.inertial.heading = heading;
  return fb;
}

// Wheel ticks in 20 ms at the base's top speed, 0.7 m/s: 164.
constexpr int kTopTicksPer20Ms = 164;

TEST(FeedbackCheck, FirstFrameIsANewReferenceThenStepsAreAccepted) {
  FeedbackCheck c;
  EXPECT_EQ(c.check(frame(1000, 5, 7), 0), FeedbackVerdict::kAcceptRebase);
  EXPECT_EQ(c.check(frame(1020, 5 + kTopTicksPer20Ms, 7 - kTopTicksPer20Ms, 300), 20 * kMs), FeedbackVerdict::kAccept);
  EXPECT_EQ(c.counters().accepted, 2u);
  EXPECT_EQ(c.counters().refused(), 0u);
  c.reset();  // after a resync anything goes once
  EXPECT_EQ(c.check(frame(7, 30000, 100, -12000), 40 * kMs), FeedbackVerdict::kAcceptRebase);
}

TEST(FeedbackCheck, RefusesATimestampThatDoesNotAdvanceOrRunsAhead) {
  FeedbackCheck c;
  c.check(frame(1000, 0, 0), 0);
  EXPECT_EQ(c.check(frame(1000, 0, 0), 20 * kMs), FeedbackVerdict::kRefuse);  // repeated
  EXPECT_EQ(c.last_fault(), FeedbackFault::kTimestamp);
  EXPECT_EQ(c.check(frame(990, 0, 0), 20 * kMs), FeedbackVerdict::kRefuse);  // backwards
  // 20 ms of host time, 1000 + 256 ms of base time: a flipped bit 0 of the high byte.
  EXPECT_EQ(c.check(frame(1256, 0, 0), 20 * kMs), FeedbackVerdict::kRefuse);
  EXPECT_EQ(c.counters().timestamp, 3u);
  // A gap the host saw too (frames lost for 400 ms) is fine, and so is moving through it (the
  // frame after the gap waits for a second one).
  EXPECT_EQ(c.check(frame(1400, 20 * kTopTicksPer20Ms, 0), 400 * kMs), FeedbackVerdict::kHold);
  EXPECT_EQ(c.check(frame(1420, 21 * kTopTicksPer20Ms, 0), 420 * kMs), FeedbackVerdict::kAccept);
}

TEST(FeedbackCheck, TimestampAndEncodersWrapAt16Bits) {
  FeedbackCheck c;
  c.check(frame(65530, 65500, 40), 0);
  EXPECT_EQ(c.check(frame(14, 100, 65500), 20 * kMs), FeedbackVerdict::kAccept);  // +136, -76 ticks
  EXPECT_EQ(c.check(frame(34, 100 + 400, 65500), 40 * kMs), FeedbackVerdict::kRefuse);
  EXPECT_EQ(c.last_fault(), FeedbackFault::kEncoder);
}

TEST(FeedbackCheck, RefusesAWheelStepBeyondTopSpeed) {
  FeedbackCheck c;
  c.check(frame(0, 1000, 1000), 0);
  EXPECT_EQ(c.check(frame(20, 1000 + 256, 1000), 20 * kMs), FeedbackVerdict::kRefuse);  // bit 8 flipped
  EXPECT_EQ(c.check(frame(20, 1000, 1000 - 256), 20 * kMs), FeedbackVerdict::kRefuse);
  EXPECT_EQ(c.counters().encoder, 2u);
  // 40 ms later (one frame lost) the wheels may have gone twice as far.
  EXPECT_EQ(c.check(frame(40, 1000 + 2 * kTopTicksPer20Ms, 1000 - 2 * kTopTicksPer20Ms), 40 * kMs),
            FeedbackVerdict::kHold);
  EXPECT_EQ(c.check(frame(60, 1000 + 3 * kTopTicksPer20Ms, 1000 - 3 * kTopTicksPer20Ms), 60 * kMs),
            FeedbackVerdict::kAccept);
  EXPECT_EQ(c.counters().encoder, 2u);
}

TEST(FeedbackCheck, RefusesATurnBeyondTheTurnRate) {
  FeedbackCheck c;
  c.check(frame(0, 0, 0, 17900), 0);
  // 180 deg/s for 20 ms is 3.6 deg, across the +-180 deg wrap.
  EXPECT_EQ(c.check(frame(20, 0, 0, -17900 + 160), 20 * kMs), FeedbackVerdict::kAccept);
  EXPECT_EQ(c.check(frame(40, 0, 0, -17740 + 1024), 40 * kMs), FeedbackVerdict::kRefuse);  // 10 deg
  EXPECT_EQ(c.last_fault(), FeedbackFault::kGyro);
  EXPECT_EQ(c.check(frame(40, 0, 0, -17740 - 200), 40 * kMs), FeedbackVerdict::kAccept);
}

TEST(FeedbackCheck, RefusesFieldsOutOfRange) {
  FeedbackCheck c;
  Feedback f = frame(0, 0, 0, 18001);
  EXPECT_EQ(c.check(f, 0), FeedbackVerdict::kRefuse);
  EXPECT_EQ(c.last_fault(), FeedbackFault::kHeadingRange);
  f = frame(0, 0, 0);
  f.inertial.heading_rate = -30000;  // 300 deg/s
  EXPECT_EQ(c.check(f, 0), FeedbackVerdict::kRefuse);
  f = frame(0, 0, 0);
  f.basic.battery = 250;  // 25 V
  EXPECT_EQ(c.check(f, 0), FeedbackVerdict::kRefuse);
  EXPECT_EQ(c.last_fault(), FeedbackFault::kBattery);
  EXPECT_EQ(c.counters().heading_range, 2u);
  EXPECT_EQ(c.counters().battery, 1u);
  // None of them became the reference.
  EXPECT_EQ(c.check(frame(0, 0, 0), 0), FeedbackVerdict::kAcceptRebase);
}

// After lost frames the bounds are wide enough for a corrupted frame (here a flipped bit 9 of
// an encoder) to fit; the step after it, back by that much in 20 ms, would then be more than the
// estimator takes. So the frame after a gap is held until the next one agrees with it.
TEST(FeedbackCheck, AfterAGapAFrameIsHeldUntilTheNextAgrees) {
  FeedbackCheck c;
  c.check(frame(0, 1000, 1000), 0);
  EXPECT_EQ(c.check(frame(20, 1000, 1000), 20 * kMs), FeedbackVerdict::kAccept);
  EXPECT_EQ(c.check(frame(100, 1000 + 200 + 512, 1000), 100 * kMs), FeedbackVerdict::kHold);  // corrupted
  EXPECT_EQ(c.check(frame(120, 1000 + 250, 1000), 120 * kMs), FeedbackVerdict::kHold);  // disagrees: held instead
  EXPECT_EQ(c.check(frame(140, 1000 + 300, 1000), 140 * kMs), FeedbackVerdict::kAccept);
  EXPECT_EQ(c.check(frame(160, 1000 + 350, 1000), 160 * kMs), FeedbackVerdict::kAccept);  // no gap: at once
  EXPECT_EQ(c.counters().held, 2u);
  EXPECT_EQ(c.counters().accepted, 4u);
  EXPECT_EQ(c.counters().refused(), 0u);
}

// The base restarted its counters with no silence long enough for a resync: three frames that
// follow each other but not the reference become a new reference.
TEST(FeedbackCheck, AConsistentChainOfRefusedFramesIsANewReference) {
  FeedbackCheck c;
  c.check(frame(30000, 20000, 20000), 0);
  c.check(frame(30020, 20000, 20000), 20 * kMs);
  EXPECT_EQ(c.check(frame(20, 0, 0), 40 * kMs), FeedbackVerdict::kRefuse);
  Feedback garbage = frame(40, 0, 0);
  garbage.basic.battery = 255;
  EXPECT_EQ(c.check(garbage, 60 * kMs), FeedbackVerdict::kRefuse);  // no link in the chain
  EXPECT_EQ(c.check(frame(40, 10, 10), 60 * kMs), FeedbackVerdict::kRefuse);
  EXPECT_EQ(c.check(frame(60, 20, 20), 80 * kMs), FeedbackVerdict::kAcceptRebase);
  EXPECT_EQ(c.counters().chain_rebases, 1u);
  EXPECT_EQ(c.check(frame(80, 30, 30), 100 * kMs), FeedbackVerdict::kAccept);
  // A chain broken by a frame that does not follow starts again.
  EXPECT_EQ(c.check(frame(5000, 30, 30), 120 * kMs), FeedbackVerdict::kRefuse);
  EXPECT_EQ(c.check(frame(9000, 30, 30), 140 * kMs), FeedbackVerdict::kRefuse);
  EXPECT_EQ(c.check(frame(100, 40, 40), 140 * kMs), FeedbackVerdict::kAccept);
}

// ---- through the driver, against the emulator ------------------------------------------------

// The emulator's true counters at each feedback frame, integrated here from its wheel speeds as
// the emulator does; a published sample is compared with the truth of the frame it came from.
struct Truth {
  std::uint16_t left = 0, right = 0, timestamp_ms = 0;
  std::int16_t heading_cdeg = 0;
  double x = 0.0, y = 0.0;
};

struct Drive {
  double v, w;
};
// Full speed straight and back, turns in place at the turn rate limit, arcs with the outer
// wheel at up to 0.7 m/s, and stops.
constexpr Drive kPattern[] = {{0.7, 0.0}, {0.0, std::numbers::pi}, {0.5, 1.7}, {-0.7, 0.0}, {0.0, -std::numbers::pi},
                              {0.3, -1.0}, {0.0, 0.0}, {0.7, 0.0}, {-0.4, 2.5}, {0.2, 0.0}};

struct StreamRig {
  explicit StreamRig(const fake::KobukiEmulatorConfig& c, const KobukiBaseConfig& bc = {})
      : emu(c), pipe(emu), base(pipe, bc), left(c.start_left_ticks), right(c.start_right_ticks),
        heading_offset(c.start_heading_rad) {}

  // Runs until the emulator has sent `frames` feedback frames, changing the drive every 1.5 s.
  void run(std::uint64_t frames) {
    Nanos next_change = t;
    std::size_t k = 0;
    while (emu.counters().frames_sent < frames) {
      if (t >= next_change) { drive = kPattern[k++ % std::size(kPattern)]; next_change += 1500 * kMs; }
      if (t % (100 * kMs) == 0) base.set_velocity(drive.v, drive.w, t);
      const double dt = 10 * kMs / static_cast<double>(kNanosPerSecond);
      left += emu.left_speed_m_s() * dt / fake::KobukiEmulator::kMetresPerTick;
      right += emu.right_speed_m_s() * dt / fake::KobukiEmulator::kMetresPerTick;
      const std::uint64_t before = emu.counters().frames_sent;
      emu.step(10 * kMs);
      t += 10 * kMs;
      if (emu.counters().frames_sent != before) truth_at_frame(t);
      base.poll(t);
      take();
    }
  }
  void truth_at_frame(Nanos now) {
    Truth tr;
    tr.left = static_cast<std::uint16_t>(static_cast<std::int64_t>(std::floor(left)) & 0xFFFF);
    tr.right = static_cast<std::uint16_t>(static_cast<std::int64_t>(std::floor(right)) & 0xFFFF);
    tr.timestamp_ms = static_cast<std::uint16_t>((now / kMs) & 0xFFFF);
    tr.heading_cdeg = static_cast<std::int16_t>(
        std::lround(wrap_angle(emu.true_pose().yaw + heading_offset) * 18000.0 / std::numbers::pi));
    tr.x = emu.true_pose().x;
    tr.y = emu.true_pose().y;
    truth.push_back(tr);
  }
  void take() {
    OdometryReading buf[KobukiBase::kOdometryQueue];
    const std::size_t n = base.take_odometry(buf);
    for (std::size_t i = 0; i < n; ++i) {
      const OdometryReading& r = buf[i];
      // The sample's frame is the recent one with its timestamp (a frame can be found a few
      // polls late, when a corrupted LEN before it held the finder); a sample whose timestamp no
      // recent frame had is compared with the nearest one.
      const Truth* match = &truth.back();
      int best = 1 << 30;
      for (std::size_t j = truth.size(); j-- > 0 && j + 32 > truth.size();) {
        const int d = std::abs(wrapping_delta(r.timestamp_ms, truth[j].timestamp_ms));
        if (d < best) { best = d; match = &truth[j]; }
      }
      const Truth& tr = *match;
      const int dl = std::abs(wrapping_delta(r.left_ticks, tr.left));
      const int dr = std::abs(wrapping_delta(r.right_ticks, tr.right));
      const int dts = std::abs(wrapping_delta(r.timestamp_ms, tr.timestamp_ms));
      int dh = 0;
      if (r.has_gyro) {  // a frame whose inertial sub-payload was corrupted into another ID has none
        dh = std::abs(static_cast<int>(std::lround(r.gyro_heading_rad * 18000.0 / std::numbers::pi)) - tr.heading_cdeg);
        dh = std::min(dh, 36000 - dh);
      }
      // The emulator rounds as we do here; one count either way is rounding, more is corruption.
      if (dl > 1 || dr > 1 || dts > 0 || dh > 1) ++wrong_samples;
      max_tick_error = std::max({max_tick_error, dl, dr});
      max_heading_error_cdeg = std::max(max_heading_error_cdeg, dh);
      max_timestamp_error_ms = std::max(max_timestamp_error_ms, dts);
      odo.update(r);
      ++published;
      if (r.rebase) ++rebases;
      // The same frames with their true contents, through a second estimator: the difference
      // is what the corrupted contents did, apart from the integration error of long steps.
      OdometryReading true_r = r;
      true_r.left_ticks = tr.left;
      true_r.right_ticks = tr.right;
      true_r.timestamp_ms = tr.timestamp_ms;
      true_r.gyro_heading_rad = tr.heading_cdeg * std::numbers::pi / 18000.0;
      true_odo.update(true_r);
      max_pose_error_m = std::max(max_pose_error_m, std::hypot(odo.pose().x - tr.x, odo.pose().y - tr.y));
      max_deviation_m = std::max(max_deviation_m, std::hypot(odo.pose().x - true_odo.pose().x, odo.pose().y - true_odo.pose().y));
      max_yaw_deviation = std::max(max_yaw_deviation, std::abs(wrap_angle(odo.pose().yaw - true_odo.pose().yaw)));
    }
  }

  fake::KobukiEmulator emu;
  fake::KobukiEmulatorPipe pipe;
  KobukiBase base;
  estimation::Odometry odo, true_odo;
  Nanos t = 0;
  Drive drive{0, 0};
  double left, right, heading_offset;
  std::vector<Truth> truth;
  std::uint64_t published = 0, rebases = 0, wrong_samples = 0;
  int max_tick_error = 0, max_heading_error_cdeg = 0, max_timestamp_error_ms = 0;
  double max_pose_error_m = 0.0, max_deviation_m = 0.0, max_yaw_deviation = 0.0;
};

TEST(KobukiFeedbackCheck, ALongCleanStreamIsNeverRefused) {
  fake::KobukiEmulatorConfig c;
  c.start_left_ticks = 65000;  // both counters wrap early on
  c.start_right_ticks = 300;
  c.start_heading_rad = 3.0;
  StreamRig r(c);
  r.truth.reserve(30'001);
  r.run(30'000);  // 10 minutes at 50 Hz
  const FeedbackCheckCounters& k = r.base.check_counters();
  EXPECT_EQ(k.refused(), 0u) << r.base.state().status;
  EXPECT_EQ(k.held, 0u);
  EXPECT_EQ(k.chain_rebases, 0u);
  EXPECT_EQ(r.rebases, 1u);  // the first sample only
  EXPECT_EQ(r.wrong_samples, 0u);
  EXPECT_GE(r.published, 29'990u);
  EXPECT_LT(r.max_pose_error_m, 0.01);
  EXPECT_STREQ(r.base.state().status, "");
}

// The same without corruption but with the stream held back in bursts and split: frames read
// late and together are no timestamp fault.
TEST(KobukiFeedbackCheck, BurstsAndSplitReadsAreNotRefused) {
  fake::KobukiEmulatorConfig c;
  c.faults.burst_frames = 4;
  c.faults.split_max_chunk = 30;
  fake::KobukiEmulator emu(c);
  fake::KobukiEmulatorPipe pipe(emu);
  KobukiBase base(pipe);
  Nanos t = 0;
  for (int i = 0; i < 5000; ++i) {
    const int phase = (i / 500) % 4;  // full speed, turn in place at 3 rad/s, stop, full speed back
    if (i % 10 == 0) base.set_velocity(phase == 0 ? 0.7 : phase == 3 ? -0.7 : 0.0, phase == 1 ? 3.0 : 0.0, t);
    emu.step(10 * kMs);
    t += 10 * kMs;
    base.poll(t);
    OdometryReading buf[KobukiBase::kOdometryQueue];
    (void)base.take_odometry(buf);
  }
  EXPECT_GT(base.state().feedback_frames, 2400u);
  EXPECT_EQ(base.check_counters().refused(), 0u) << base.state().status;
  EXPECT_EQ(base.check_counters().chain_rebases, 0u);
}

fake::KobukiEmulatorConfig corrupted_stream() {
  fake::KobukiEmulatorConfig c;
  c.seed = 2024;
  c.start_left_ticks = 60000;
  c.start_right_ticks = 1000;
  c.start_heading_rad = -2.0;
  c.faults.bit_flip_per_byte = 0.01;
  return c;
}

// 50,000 frames with 1 % of their bytes corrupted. About half the frames fail the checksum;
// of those that pass, the corrupted ones must not reach the published odometry as a step the
// base did not make. What the check cannot tell from motion (a flip within one frame's worth of
// travel) is published and undone by the next frame, so the published counters are never
// further from the truth than that, and the integrated pose stays with the true one.
TEST(KobukiFeedbackCheck, OnePercentCorruptedBytesPublishNoJumps) {
  StreamRig r(corrupted_stream());
  r.truth.reserve(50'001);
  r.run(50'000);
  const FeedbackCheckCounters& k = r.base.check_counters();
  const FinderCounters& f = r.base.finder_counters();
  const std::uint64_t passed = k.accepted + k.held + k.refused();
  std::printf("1%% corruption: %llu frames sent, %llu checksum errors, %llu frames with basic data passed the "
              "checksum, %llu refused (timestamp %llu, encoder %llu, gyro %llu, heading range %llu, battery %llu), "
              "%llu held after a gap, %llu chain rebases; published %llu samples, %llu differ from the truth "
              "(max %d ticks, %d cdeg, %d ms); pose from the published samples vs from the true contents of the same "
              "frames: max %.4f m, %.4f rad; vs the true pose: max %.4f m, final %.4f m, %.4f rad\n",
              static_cast<unsigned long long>(r.emu.counters().frames_sent),
              static_cast<unsigned long long>(f.checksum_errors), static_cast<unsigned long long>(passed),
              static_cast<unsigned long long>(k.refused()), static_cast<unsigned long long>(k.timestamp),
              static_cast<unsigned long long>(k.encoder), static_cast<unsigned long long>(k.gyro),
              static_cast<unsigned long long>(k.heading_range), static_cast<unsigned long long>(k.battery),
              static_cast<unsigned long long>(k.held), static_cast<unsigned long long>(k.chain_rebases),
              static_cast<unsigned long long>(r.published), static_cast<unsigned long long>(r.wrong_samples),
              r.max_tick_error, r.max_heading_error_cdeg, r.max_timestamp_error_ms, r.max_deviation_m,
              r.max_yaw_deviation, r.max_pose_error_m,
              std::hypot(r.odo.pose().x - r.emu.true_pose().x, r.odo.pose().y - r.emu.true_pose().y),
              std::abs(wrap_angle(r.odo.pose().yaw - r.emu.true_pose().yaw)));
  EXPECT_EQ(r.base.state().firmware, FirmwareCheck::kOk);
  EXPECT_GT(r.published, 8'000u);  // the rest failed the checksum, were refused or held
  EXPECT_GT(k.refused(), 30u);
  // No published sample is further from the true counters than one frame's worth of the base's
  // motion at top speed (a flip the bounds cannot see), where an unchecked one can be 32768.
  EXPECT_LE(r.max_tick_error, kTopTicksPer20Ms);
  EXPECT_LE(r.max_heading_error_cdeg, 360);
  EXPECT_LT(r.wrong_samples, r.published / 200);
  // So the pose integrated from what was published stays with the pose integrated from the true
  // contents of the same frames. (The true pose itself is further off, printed above: with half
  // the frames lost the estimator's steps are about 100 ms long, and its midpoint integration
  // of the tight arcs in this drive errs by a few cm per minute; that is the estimator's, not
  // the check's.)
  EXPECT_LT(r.max_deviation_m, 0.02);
  EXPECT_LT(r.max_yaw_deviation, 0.05);
  EXPECT_EQ(r.odo.rejected_steps(), 0u);  // the estimator never had to refuse a step
  EXPECT_NE(std::strstr(r.base.state().status, "feedback frames refused as implausible"), nullptr)
      << r.base.state().status;
}

// The same stream with the check's bounds opened up: the comparison above does see the jumps.
TEST(KobukiFeedbackCheck, WithoutTheBoundsTheSameStreamPublishesJumps) {
  KobukiBaseConfig bc;
  bc.check.max_wheel_speed_m_s = 1e9;
  bc.check.max_turn_rate_deg_s = 1e9;
  bc.check.timestamp_slack_ms = 1'000'000;
  StreamRig r(corrupted_stream(), bc);
  r.truth.reserve(50'001);
  r.run(50'000);
  std::printf("unbounded: %llu of %llu published samples differ from the truth, max %d ticks, %d cdeg; "
              "pose deviation max %.4f m\n", static_cast<unsigned long long>(r.wrong_samples),
              static_cast<unsigned long long>(r.published), r.max_tick_error, r.max_heading_error_cdeg, r.max_deviation_m);
  EXPECT_GT(r.max_tick_error, 4000);
  EXPECT_GT(r.max_deviation_m, 0.1);
}

}  // namespace
}  // namespace commap::hal::kobuki
