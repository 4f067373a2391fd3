// A Kobuki base in software, speaking the real byte protocol: it parses command frames, drives
// its wheels as the firmware interprets Base Control, integrates them into a true pose, streams
// 50 Hz feedback (IDs 1, 3, 4, 5, 6, 13, 16) with consistent fields, answers Request Extra and
// Get Controller Gain, and injects faults into what it sends. It runs in virtual time: step(dt)
// advances it, nothing sleeps. Transports: kobuki_emulator_pipe.hpp (in memory) and
// kobuki_emulator_pty.hpp (a real pseudo-terminal).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "common/ring_buffer.hpp"
#include "common/rng.hpp"
#include "common/pose.hpp"
#include "hal/clock.hpp"
#include "hal/kobuki/commands.hpp"
#include "hal/kobuki/feedback.hpp"
#include "hal/kobuki/frame_finder.hpp"

namespace commap::hal::fake {

// Faults injected into the base-to-host stream (probabilities per byte or per frame).
struct KobukiFaults {
  double bit_flip_per_byte = 0.0;     // one random bit of the byte flipped
  double drop_per_byte = 0.0;         // the byte never sent
  double garbage_per_frame = 0.0;     // 1..32 random bytes before the frame
  double false_header_per_frame = 0.0;  // 0xAA 0x55, a random LEN and a few random bytes
  int burst_frames = 0;               // > 1: hold output until this many frames are queued
  std::size_t split_max_chunk = 0;    // > 0: take_output() hands out 1..this many bytes a call
};

struct KobukiEmulatorConfig {
  std::uint8_t firmware_major = 1, firmware_minor = 2, firmware_patch = 0;
  std::uint8_t hardware_major = 1, hardware_minor = 0, hardware_patch = 4;
  std::uint32_t udid[3] = {0x1A2B3C4D, 0x00C0FFEE, 0x12345678};
  std::uint8_t battery_decivolts = 162;
  std::uint8_t charger = 0;
  std::uint16_t start_left_ticks = 0, start_right_ticks = 0;  // e.g. near 65535 to test wrapping
  double start_heading_rad = 0.0;  // the gyro's heading at power-up is arbitrary
  std::uint64_t seed = 1;
  KobukiFaults faults;
};

struct KobukiEmulatorCounters {
  std::uint64_t frames_sent = 0, bytes_sent = 0;
  std::uint64_t commands = 0, base_controls = 0, request_extras = 0, malformed_commands = 0,
                unknown_commands = 0, sounds = 0, gpo_writes = 0, gain_sets = 0;
  std::uint64_t bit_flips = 0, dropped_bytes = 0, garbage_bytes = 0, false_headers = 0;
  std::uint64_t output_overflow = 0;  // bytes lost because nobody read them
};

class KobukiEmulator {
 public:
  static constexpr Nanos kFeedbackPeriod = 20 * kNanosPerMilli;
  static constexpr double kMetresPerTick = 0.000085292090497737556558;

  explicit KobukiEmulator(const KobukiEmulatorConfig& config = {});

  // Host-to-base bytes (commands), in chunks of any size. Ignored while powered off.
  void receive(std::span<const std::uint8_t> bytes);
  // Advances virtual time by dt: moves the wheels and queues a feedback frame every 20 ms.
  void step(Nanos dt);
  // Base-to-host bytes queued so far (split as the faults say). Returns how many were copied.
  std::size_t take_output(std::span<std::uint8_t> out);
  void clear_output() { out_.clear(); held_frames_ = 0; }

  // Off: no stream, no motion, commands ignored. On again: the firmware boots, so its timestamp,
  // encoders (to the configured start values) and gyro heading (to 0) restart.
  void set_powered(bool on);
  bool powered() const { return powered_; }
  KobukiFaults& faults() { return config_.faults; }
  void set_bumper(std::uint8_t v) { bumper_ = v; }
  void set_cliff(std::uint8_t v) { cliff_ = v; }
  void set_wheel_drop(std::uint8_t v) { wheel_drop_ = v; }
  void set_battery(std::uint8_t decivolts, std::uint8_t charger) { battery_ = decivolts; charger_ = charger; }

  const Pose2& true_pose() const { return pose_; }
  const kobuki::BaseControl& base_control() const { return command_; }
  double left_speed_m_s() const { return left_speed_; }
  double right_speed_m_s() const { return right_speed_; }
  std::uint16_t gpo() const { return gpo_; }
  Nanos now() const { return now_; }
  const KobukiEmulatorCounters& counters() const { return counters_; }
  const kobuki::FinderCounters& command_finder_counters() const { return finder_.counters(); }

 private:
  void on_command(const kobuki::Command& c);
  void advance(Nanos dt);
  void emit_feedback();
  void emit_frame(const kobuki::FrameBuffer& f);
  void push_byte(std::uint8_t b);
  bool chance(double p) { return p > 0.0 && rng_.uniform() < p; }

  KobukiEmulatorConfig config_;
  SplitMix64 rng_;  // common/rng.hpp: the same faults with every standard library
  kobuki::FrameFinder finder_;
  RingBuffer<std::uint8_t, 16384> out_;
  std::size_t held_frames_ = 0;

  bool powered_ = true;
  Nanos now_ = 0;
  Nanos next_feedback_ = kFeedbackPeriod;  // the first frame 20 ms after power-up
  Pose2 pose_;
  double left_ticks_ = 0.0, right_ticks_ = 0.0;
  Nanos boot_time_ = 0;       // the firmware's timestamp counts from here
  double gyro_offset_ = 0.0;  // gyro heading = true heading + this
  double left_speed_ = 0.0, right_speed_ = 0.0;  // m/s
  kobuki::BaseControl command_;
  std::uint16_t gpo_ = 0;
  std::uint16_t pending_extra_ = 0;
  bool pending_gain_ = false;
  kobuki::ControllerGain gain_ = kobuki::kFactoryGain;
  std::uint8_t gyro_frame_id_ = 0;
  std::uint8_t bumper_ = 0, cliff_ = 0, wheel_drop_ = 0;
  std::uint8_t battery_, charger_;
  KobukiEmulatorCounters counters_;
};

}  // namespace commap::hal::fake
