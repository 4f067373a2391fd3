// The Kobuki emulator on its own: 50 Hz frames in virtual time with fields that agree with the
// motion, answers to Request Extra and Get Controller Gain, power, and each injected fault.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "hal/fake/kobuki_emulator.hpp"
#include "hal/kobuki/frame_finder.hpp"

namespace commap::hal::fake {
namespace {

using namespace commap::hal::kobuki;
constexpr Nanos kMs = kNanosPerMilli;

// Decodes everything the emulator queued so far.
std::vector<Feedback> drain(KobukiEmulator& emu, FrameFinder& finder, bool clean = true) {
  std::vector<Feedback> out;
  std::vector<std::uint8_t> buf(65536);
  std::size_t n;
  while ((n = emu.take_output(buf)) > 0) {
    finder.push(std::span<const std::uint8_t>(buf.data(), n), [&](std::span<const std::uint8_t> p) {
      Feedback fb;
      const PayloadCounts c = decode_payload(p, fb);
      if (clean) {
        EXPECT_EQ(c.malformed, 0u);
      }
      out.push_back(fb);
    });
  }
  return out;
}

TEST(KobukiEmulator, FiftyHertzWithSteppedTimestamps) {
  KobukiEmulator emu;
  FrameFinder f;
  emu.step(1000 * kMs);
  const auto frames = drain(emu, f);
  ASSERT_EQ(frames.size(), 50u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].basic.timestamp_ms, 20 * (i + 1));
    for (std::uint8_t id : {1, 3, 4, 5, 6, 13, 16}) EXPECT_TRUE(frames[i].has(id));
    EXPECT_EQ(frames[i].gyro.samples, 2);
    EXPECT_EQ(frames[i].basic.battery, 162);
  }
  EXPECT_EQ(f.counters().checksum_errors, 0u);
  // Steps of any size give the same rhythm.
  KobukiEmulator emu2;
  for (int i = 0; i < 333; ++i) emu2.step(3 * kMs);
  FrameFinder f2;
  EXPECT_EQ(drain(emu2, f2).size(), 49u);  // 999 ms
}

TEST(KobukiEmulator, EncodersAndPoseFollowBaseControl) {
  KobukiEmulatorConfig c;
  c.start_left_ticks = 65000;
  KobukiEmulator emu(c);
  emu.receive(encode(BaseControl{200, 0}).span());
  FrameFinder f;
  emu.step(1000 * kMs);
  const auto frames = drain(emu, f);
  ASSERT_EQ(frames.size(), 50u);
  EXPECT_NEAR(emu.true_pose().x, 0.2, 1e-9);
  EXPECT_NEAR(emu.true_pose().y, 0.0, 1e-12);
  const int ticks = static_cast<std::uint16_t>(frames.back().basic.left_encoder - 65000);
  EXPECT_NEAR(ticks, 0.2 / KobukiEmulator::kMetresPerTick, 1.0);  // 2345 ticks, across the wrap
  EXPECT_EQ(frames.back().basic.left_encoder, static_cast<std::uint16_t>(65000 + ticks));
  // Both wheels travel alike (the left one through the wrap).
  EXPECT_EQ(static_cast<std::uint16_t>(frames.back().basic.right_encoder - frames.front().basic.right_encoder),
            static_cast<std::uint16_t>(frames.back().basic.left_encoder - frames.front().basic.left_encoder));
  EXPECT_EQ(frames.back().inertial.heading, 0);
}

// The real base has no command timeout: it keeps its last setpoint for as long as nobody sends
// another (only the host's driver times it out). So does the emulator, and so the bench shows
// what a dead process does to a driving base, and that the stop helper is what stops it.
TEST(KobukiEmulator, KeepsItsLastSetpointWithoutATimeout) {
  KobukiEmulator emu;
  emu.receive(encode(BaseControl{300, 0}).span());
  for (int i = 0; i < 30; ++i) emu.step(1000 * kMs);  // 30 s and not one command more
  EXPECT_NEAR(emu.left_speed_m_s(), 0.3, 1e-9);
  EXPECT_NEAR(emu.right_speed_m_s(), 0.3, 1e-9);
  EXPECT_NEAR(emu.true_pose().x, 9.0, 1e-6);
  emu.receive(encode(BaseControl{0, 0}).span());  // what `commap --stop-base` sends
  emu.step(20 * kMs);
  EXPECT_EQ(emu.left_speed_m_s(), 0.0);
  EXPECT_EQ(emu.right_speed_m_s(), 0.0);
}

TEST(KobukiEmulator, GyroFollowsATurnInPlace) {
  KobukiEmulatorConfig c;
  c.start_heading_rad = 0.5;
  KobukiEmulator emu(c);
  emu.receive(encode(BaseControl{115, 1}).span());  // 1 rad/s left
  FrameFinder f;
  emu.step(1000 * kMs);
  const auto frames = drain(emu, f);
  ASSERT_EQ(frames.size(), 50u);
  EXPECT_NEAR(emu.true_pose().yaw, 1.0, 1e-9);
  EXPECT_NEAR(emu.true_pose().x, 0.0, 1e-12);
  const Feedback& last = frames.back();
  EXPECT_EQ(last.inertial.heading, std::lround(1.5 * 18000 / std::numbers::pi));  // + power-up offset
  EXPECT_EQ(last.inertial.heading_rate, std::lround(18000 / std::numbers::pi));
  EXPECT_EQ(last.gyro.sample[0].z, std::lround(180 / std::numbers::pi / 0.00875));
  // Opposite wheel travel (the left counter runs backwards from 0 and floors to whole ticks).
  EXPECT_NEAR(static_cast<std::int16_t>(last.basic.left_encoder), -static_cast<std::int16_t>(last.basic.right_encoder), 1);
}

TEST(KobukiEmulator, AnswersRequestsInTheNextFrameOnce) {
  KobukiEmulator emu;
  emu.receive(encode(RequestExtra{kExtraHardwareVersion | kExtraFirmwareVersion | kExtraUdid}).span());
  emu.receive(encode(ControllerGain{1, 5, 6, 7}).span());
  emu.receive(encode(GetControllerGain{}).span());
  emu.receive(encode(GeneralPurposeOutput{0x0F0F}).span());
  FrameFinder f;
  emu.step(40 * kMs);
  const auto frames = drain(emu, f);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(frames[0].has(kFbHardwareVersion));
  EXPECT_TRUE(frames[0].has(kFbFirmwareVersion));
  EXPECT_TRUE(frames[0].has(kFbUdid));
  EXPECT_TRUE(frames[0].has(kFbControllerInfo));
  EXPECT_EQ(frames[0].firmware.major, 1);
  EXPECT_EQ(frames[0].firmware.minor, 2);
  EXPECT_EQ(frames[0].hardware.patch, 4);
  EXPECT_EQ(frames[0].udid.udid1, 0x00C0FFEEu);
  EXPECT_EQ(frames[0].controller.p, 5u);
  EXPECT_FALSE(frames[1].has(kFbFirmwareVersion));
  EXPECT_EQ(emu.gpo(), 0x0F0F);
  EXPECT_EQ(emu.counters().commands, 4u);
}

TEST(KobukiEmulator, PoweredOffSendsNothingAndIgnoresCommands) {
  KobukiEmulator emu;
  emu.set_powered(false);
  emu.receive(encode(BaseControl{200, 0}).span());
  emu.step(500 * kMs);
  FrameFinder f;
  EXPECT_TRUE(drain(emu, f).empty());
  EXPECT_EQ(emu.counters().commands, 0u);
  emu.set_powered(true);
  emu.step(100 * kMs);
  EXPECT_EQ(drain(emu, f).size(), 5u);
  EXPECT_EQ(emu.true_pose().x, 0.0);
}

TEST(KobukiEmulator, InjectsEachFault) {
  KobukiEmulatorConfig c;
  c.seed = 3;
  c.faults.bit_flip_per_byte = 0.01;
  c.faults.drop_per_byte = 0.01;
  c.faults.garbage_per_frame = 0.1;
  c.faults.false_header_per_frame = 0.1;
  KobukiEmulator emu(c);
  FrameFinder f;
  std::vector<Feedback> frames;
  for (int s = 0; s < 20; ++s) {  // 1000 frames, 81,000 bytes, drained every second
    emu.step(1000 * kMs);
    const auto got = drain(emu, f, false);
    frames.insert(frames.end(), got.begin(), got.end());
  }
  const auto& n = emu.counters();
  EXPECT_EQ(n.output_overflow, 0u);
  EXPECT_EQ(n.frames_sent, 1000u);
  EXPECT_NEAR(static_cast<double>(n.bit_flips), 810, 120);
  EXPECT_NEAR(static_cast<double>(n.dropped_bytes), 810, 120);
  EXPECT_NEAR(static_cast<double>(n.false_headers), 100, 35);
  EXPECT_GT(n.garbage_bytes, 500u);
  // A frame arrives whole when none of its 81 bytes is flipped or dropped: 1000 x 0.99^162 = 196
  // expected, sd 12.5; within 4 sd of that (a garbage run or false header costs a few more).
  EXPECT_LT(frames.size(), 246u);
  EXPECT_GT(frames.size(), 140u);
  EXPECT_GT(f.counters().checksum_errors, 100u);
}

TEST(KobukiEmulator, SplitsAndBursts) {
  KobukiEmulatorConfig c;
  c.faults.split_max_chunk = 7;
  c.faults.burst_frames = 3;
  KobukiEmulator emu(c);
  std::uint8_t buf[512];
  emu.step(40 * kMs);
  EXPECT_EQ(emu.take_output(buf), 0u);  // two frames held back
  emu.step(20 * kMs);
  std::size_t total = 0, n, calls = 0;
  while ((n = emu.take_output(buf)) > 0) {
    EXPECT_LE(n, 7u);
    total += n;
    ++calls;
  }
  EXPECT_EQ(total, 3u * 81u);
  EXPECT_GE(calls, 3u * 81u / 7u);
}

}  // namespace
}  // namespace commap::hal::fake
