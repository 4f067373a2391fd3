// The Kobuki emulator (see kobuki_emulator.hpp).
#include "hal/fake/kobuki_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hal/kobuki/base_control.hpp"

namespace commap::hal::fake {

using namespace commap::hal::kobuki;

KobukiEmulator::KobukiEmulator(const KobukiEmulatorConfig& config)
    : config_(config), rng_(config.seed), battery_(config.battery_decivolts), charger_(config.charger) {
  left_ticks_ = config.start_left_ticks;
  right_ticks_ = config.start_right_ticks;
  gyro_offset_ = config.start_heading_rad;
}

void KobukiEmulator::set_powered(bool on) {
  if (powered_ && !on) {
    // Power off: the wheels stop and the setpoint is forgotten.
    command_ = {};
    left_speed_ = right_speed_ = 0.0;
    clear_output();
  }
  if (!powered_ && on) {
    next_feedback_ = now_ + kFeedbackPeriod;
    boot_time_ = now_;
    left_ticks_ = config_.start_left_ticks;
    right_ticks_ = config_.start_right_ticks;
    gyro_offset_ = -pose_.yaw;
    gyro_frame_id_ = 0;
  }
  powered_ = on;
}

void KobukiEmulator::receive(std::span<const std::uint8_t> bytes) {
  if (!powered_) return;
  finder_.push(bytes, [&](std::span<const std::uint8_t> payload) {
    SubPayloadReader r(payload);
    SubPayload s;
    while (r.next(s)) {
      Command c;
      switch (decode_command(s, c)) {
        case DecodeStatus::kOk: ++counters_.commands; on_command(c); break;
        case DecodeStatus::kMalformed: ++counters_.malformed_commands; break;
        case DecodeStatus::kUnknown: ++counters_.unknown_commands; break;
      }
    }
  });
}

void KobukiEmulator::on_command(const Command& c) {
  switch (c.id) {
    case kCmdBaseControl: {
      ++counters_.base_controls;
      command_ = c.base_control;
      const WheelSpeeds ws = wheel_speeds_from_base_control(command_);
      left_speed_ = ws.left_mm_s / 1000.0;
      right_speed_ = ws.right_mm_s / 1000.0;
      break;
    }
    case kCmdRequestExtra: ++counters_.request_extras; pending_extra_ |= c.request_extra.flags; break;
    case kCmdGeneralPurposeOutput: ++counters_.gpo_writes; gpo_ = c.gpo.value; break;
    case kCmdSetControllerGain: ++counters_.gain_sets; gain_ = c.gain; break;
    case kCmdGetControllerGain: pending_gain_ = true; break;
    case kCmdSound: case kCmdSoundSequence: ++counters_.sounds; break;
    default: break;
  }
}

void KobukiEmulator::advance(Nanos dt) {
  if (dt <= 0) return;
  const double t = static_cast<double>(dt) / kNanosPerSecond;
  const double v = 0.5 * (left_speed_ + right_speed_);
  const double w = (right_speed_ - left_speed_) / kTrackWidthM;
  // Exact integration of a constant-velocity arc.
  if (std::abs(w) < 1e-12) {
    pose_.x += v * t * std::cos(pose_.yaw);
    pose_.y += v * t * std::sin(pose_.yaw);
  } else {
    const double th1 = pose_.yaw + w * t;
    pose_.x += v / w * (std::sin(th1) - std::sin(pose_.yaw));
    pose_.y -= v / w * (std::cos(th1) - std::cos(pose_.yaw));
  }
  pose_.yaw = wrap_angle(pose_.yaw + w * t);
  left_ticks_ += left_speed_ * t / kMetresPerTick;
  right_ticks_ += right_speed_ * t / kMetresPerTick;
}

void KobukiEmulator::step(Nanos dt) {
  const Nanos end = now_ + dt;
  while (powered_ && next_feedback_ <= end) {
    advance(next_feedback_ - now_);
    now_ = next_feedback_;
    emit_feedback();
    next_feedback_ += kFeedbackPeriod;
  }
  if (powered_) advance(end - now_);
  else next_feedback_ = end + kFeedbackPeriod;
  now_ = end;
}

namespace {
std::uint16_t wrap_ticks(double ticks) {
  const double f = std::floor(ticks);
  return static_cast<std::uint16_t>(static_cast<std::int64_t>(std::fmod(f, 65536.0) + 65536.0) & 0xFFFF);
}
}  // namespace

void KobukiEmulator::emit_feedback() {
  const double w = (right_speed_ - left_speed_) / kTrackWidthM;
  const double heading_deg = wrap_angle(pose_.yaw + gyro_offset_) * 180.0 / std::numbers::pi;
  const double rate_deg = w * 180.0 / std::numbers::pi;
  Feedback fb;
  BasicSensorData& b = fb.basic;
  b.timestamp_ms = static_cast<std::uint16_t>(((now_ - boot_time_) / kNanosPerMilli) & 0xFFFF);
  b.bumper = bumper_;
  b.wheel_drop = wheel_drop_;
  b.cliff = cliff_;
  b.left_encoder = wrap_ticks(left_ticks_);
  b.right_encoder = wrap_ticks(right_ticks_);
  b.left_pwm = static_cast<std::int8_t>(std::clamp(left_speed_ * 100.0, -100.0, 100.0));
  b.right_pwm = static_cast<std::int8_t>(std::clamp(right_speed_ * 100.0, -100.0, 100.0));
  b.charger = charger_;
  b.battery = battery_;
  fb.dock_ir = {0, 0, 0};
  fb.inertial.heading = static_cast<std::int16_t>(std::lround(std::clamp(heading_deg * 100.0, -18000.0, 18000.0)));
  fb.inertial.heading_rate = static_cast<std::int16_t>(std::lround(std::clamp(rate_deg * 100.0, -32768.0, 32767.0)));
  fb.cliff = {cliff_ & 1 ? std::uint16_t{80} : std::uint16_t{2600}, cliff_ & 2 ? std::uint16_t{80} : std::uint16_t{2650},
              cliff_ & 4 ? std::uint16_t{80} : std::uint16_t{2700}};
  fb.current = {static_cast<std::uint8_t>(std::abs(left_speed_) * 50), static_cast<std::uint8_t>(std::abs(right_speed_) * 50)};
  fb.gyro.frame_id = gyro_frame_id_++;
  fb.gyro.samples = 2;
  const auto z = static_cast<std::int16_t>(std::lround(std::clamp(rate_deg / 0.00875, -32768.0, 32767.0)));
  fb.gyro.sample[0] = {0, 0, z};
  fb.gyro.sample[1] = {0, 0, z};
  fb.gpi.digital = 0;
  fb.gpi.analog = {0, 0, 0, 0};

  PayloadBuilder p;
  for (std::uint8_t id : {kFbBasicSensorData, kFbDockingIr, kFbInertialSensor, kFbCliff, kFbCurrent,
                          kFbRawGyro, kFbGeneralPurposeInput}) {
    (void)p.append(id, fb);
  }
  // Requested data rides along in the next feedback frame.
  if (pending_extra_ & kExtraHardwareVersion) {
    fb.hardware.raw = version_raw(config_.hardware_major, config_.hardware_minor, config_.hardware_patch);
    (void)p.append(kFbHardwareVersion, fb);
  }
  if (pending_extra_ & kExtraFirmwareVersion) {
    fb.firmware.raw = version_raw(config_.firmware_major, config_.firmware_minor, config_.firmware_patch);
    (void)p.append(kFbFirmwareVersion, fb);
  }
  if (pending_extra_ & kExtraUdid) {
    fb.udid = {config_.udid[0], config_.udid[1], config_.udid[2]};
    (void)p.append(kFbUdid, fb);
  }
  if (pending_gain_) {
    fb.controller = gain_;
    (void)p.append(kFbControllerInfo, fb);
  }
  pending_extra_ = 0;
  pending_gain_ = false;
  emit_frame(p.frame());
}

void KobukiEmulator::push_byte(std::uint8_t b) {
  if (!out_.push(b)) ++counters_.output_overflow;
}

void KobukiEmulator::emit_frame(const FrameBuffer& f) {
  const KobukiFaults& fl = config_.faults;
  if (chance(fl.garbage_per_frame)) {
    const int n = 1 + static_cast<int>(rng_.next() % 32);
    for (int i = 0; i < n; ++i) push_byte(static_cast<std::uint8_t>(rng_.next()));
    counters_.garbage_bytes += static_cast<std::uint64_t>(n);
  }
  if (chance(fl.false_header_per_frame)) {
    push_byte(kHeader0);
    push_byte(kHeader1);
    push_byte(static_cast<std::uint8_t>(rng_.next()));
    const int n = static_cast<int>(rng_.next() % 8);
    for (int i = 0; i < n; ++i) push_byte(static_cast<std::uint8_t>(rng_.next()));
    ++counters_.false_headers;
  }
  for (std::uint8_t byte : f.span()) {
    if (chance(fl.drop_per_byte)) { ++counters_.dropped_bytes; continue; }
    if (chance(fl.bit_flip_per_byte)) {
      byte = static_cast<std::uint8_t>(byte ^ (1u << (rng_.next() % 8)));
      ++counters_.bit_flips;
    }
    push_byte(byte);
  }
  ++counters_.frames_sent;
  counters_.bytes_sent += f.size;
  ++held_frames_;
}

std::size_t KobukiEmulator::take_output(std::span<std::uint8_t> out) {
  const KobukiFaults& fl = config_.faults;
  if (fl.burst_frames > 1 && held_frames_ < static_cast<std::size_t>(fl.burst_frames)) return 0;
  std::size_t n = std::min(out.size(), out_.size());
  if (fl.split_max_chunk > 0 && n > 0) n = std::min(n, 1 + static_cast<std::size_t>(rng_.next() % fl.split_max_chunk));
  for (std::size_t i = 0; i < n; ++i) out[i] = *out_.pop();
  if (out_.empty()) held_frames_ = 0;
  return n;
}

}  // namespace commap::hal::fake
