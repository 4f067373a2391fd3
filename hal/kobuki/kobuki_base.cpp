// The Kobuki base driver (see kobuki_base.hpp).
#include "hal/kobuki/kobuki_base.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "common/capacities.hpp"
#include "hal/kobuki/base_control.hpp"

namespace commap::hal::kobuki {
namespace {

constexpr double kCentiDegToRad = std::numbers::pi / 18000.0;
// Reads of 256 bytes per poll (common/capacities.hpp says why).
constexpr int kMaxReadsPerPoll = capacity::kSerialReadsPerPoll;

}  // namespace

BatteryLevel battery_level(double volts, double low_v, double dangerous_v) {
  if (!(volts > 0.0)) return BatteryLevel::kUnknown;
  if (volts <= dangerous_v) return BatteryLevel::kDangerous;
  if (volts <= low_v) return BatteryLevel::kLow;
  return BatteryLevel::kNormal;
}

ChargingState charging_state(std::uint8_t charger) {
  switch (charger) {
    case 0: return ChargingState::kDischarging;
    case 2: return ChargingState::kDockingCharged;
    case 6: return ChargingState::kDockingCharging;
    case 18: return ChargingState::kAdapterCharged;
    case 22: return ChargingState::kAdapterCharging;
    default: return ChargingState::kUnknown;
  }
}

KobukiBase::KobukiBase(SerialPort& port, const KobukiBaseConfig& config)
    : port_(port), config_(config), check_(config.check) {}

void KobukiBase::set_velocity(double v, double w, Nanos now) {
  setpoint_ = base_control_from_velocity(v, w);
  setpoint_time_ = now;
  have_setpoint_ = true;
}

BaseControl KobukiBase::effective_setpoint(Nanos now) const {
  if (!have_setpoint_ || now - setpoint_time_ > config_.watchdog) return {};
  if (state_.firmware != FirmwareCheck::kOk) return {};
  return setpoint_;
}

bool KobukiBase::send(const FrameBuffer& frame) {
  if (!port_.write_all(frame.span())) {
    ++counters_.write_failures;
    return false;
  }
  return true;
}

void KobukiBase::send_setpoint(Nanos now) {
  if (send(encode(effective_setpoint(now)))) ++state_.commands_sent;
}

std::size_t KobukiBase::take_odometry(std::span<OdometryReading> out) {
  std::size_t n = 0;
  while (n < out.size() && !odometry_.empty()) out[n++] = *odometry_.pop();
  return n;
}

void KobukiBase::on_connect(Nanos now) {
  // Bytes from before the loss belong to another stream; the base may have been power cycled,
  // so the encoders and the gyro are re-based and the version asked again.
  finder_.reset();
  check_.reset();
  rebase_next_ = true;
  version_answered_ = false;
  state_.firmware = FirmwareCheck::kPending;
  send(encode(GeneralPurposeOutput{config_.gpo}));
  request_versions(now);
}

void KobukiBase::request_versions(Nanos now) {
  send(encode(RequestExtra{kExtraHardwareVersion | kExtraFirmwareVersion | kExtraUdid}));
  ++counters_.version_requests;
  last_version_request_ = now;
}

void KobukiBase::publish_odometry(const Feedback& fb, Nanos now) {
  const BasicSensorData& b = fb.basic;
  OdometryReading r;
  r.left_ticks = b.left_encoder;
  r.right_ticks = b.right_encoder;
  r.timestamp_ms = b.timestamp_ms;
  if (config_.use_gyro && fb.has(kFbInertialSensor)) {
    r.has_gyro = true;
    r.gyro_heading_rad = fb.inertial.heading * kCentiDegToRad;
  }
  r.rebase = rebase_next_;
  r.stamp = now;
  rebase_next_ = false;
  if (odometry_.full()) {
    // Nobody took the samples for a second: drop the oldest, but never its rebase flag, or the
    // estimator would take a counter restart for a step.
    ++state_.odometry_dropped;
    const OdometryReading dropped = *odometry_.pop();
    if (dropped.rebase) odometry_[0].rebase = true;
  }
  state_.odometry = r;
  ++state_.odometry_samples;
  (void)odometry_.push(r);  // there is room: the oldest was dropped above when full
}

void KobukiBase::on_payload(std::span<const std::uint8_t> payload, Nanos now) {
  const PayloadCounts c = decode_payload(payload, feedback_);
  counters_.subpayloads_ok += c.ok;
  counters_.malformed_subpayloads += c.malformed;
  counters_.unknown_subpayloads += c.unknown;
  const Feedback& fb = feedback_;
  if (fb.has(kFbFirmwareVersion)) {
    version_answered_ = true;
    state_.firmware_major = fb.firmware.major;
    state_.firmware_minor = fb.firmware.minor;
    state_.firmware_patch = fb.firmware.patch;
    // An old 2-byte code the vendor does not map is no version at all: never driven.
    state_.firmware = fb.firmware.known && fb.firmware.major == 1 ? FirmwareCheck::kOk : FirmwareCheck::kUnsupported;
  }
  if (fb.has(kFbHardwareVersion)) {
    state_.hardware_major = fb.hardware.major;
    state_.hardware_minor = fb.hardware.minor;
    state_.hardware_patch = fb.hardware.patch;
  }
  if (fb.has(kFbUdid)) {
    state_.udid[0] = fb.udid.udid0;
    state_.udid[1] = fb.udid.udid1;
    state_.udid[2] = fb.udid.udid2;
    state_.have_udid = true;
  }
  if (!fb.has(kFbBasicSensorData)) return;

  // The silence is measured from the last frame that came, accepted or not: frames refused
  // after a restart are no silence.
  const Nanos silence = now - last_frame_;
  const bool had_frame = have_frame_;
  have_frame_ = true;
  last_frame_ = now;
  if (had_frame && silence > config_.resync_gap) {
    ++counters_.resyncs;
    if (silence > config_.bridge_gap) {
      ++counters_.gap_rebases;
      check_.reset();
      rebase_next_ = true;
    }
    version_answered_ = false;
    request_versions(now);
  }
  // A frame that passed the checksum but not the plausibility check is as if it never came:
  // no sample, no state, no setpoint (the watchdog in poll() still runs). One held after a gap
  // until the next frame agrees with it is used for everything but its odometry sample.
  const FeedbackVerdict verdict = check_.check(fb, now);
  if (verdict == FeedbackVerdict::kRefuse) return;
  if (verdict == FeedbackVerdict::kAcceptRebase) rebase_next_ = true;
  if (check_.counters().chain_rebases != chain_rebases_seen_) {
    // The base restarted its counters without a silence long enough for a resync (switched off
    // and on quickly): as after a resync, its version is asked again.
    chain_rebases_seen_ = check_.counters().chain_rebases;
    // Unless one went out within the retry period (a resync just asked, after the silence, so
    // its answer is the restarted firmware's; poll() repeats it until answered).
    if (now - last_version_request_ >= config_.version_retry) {
      version_answered_ = false;
      request_versions(now);
    }
  }
  const BasicSensorData& b = fb.basic;
  if (verdict != FeedbackVerdict::kHold) publish_odometry(fb, now);
  if (fb.has(kFbInertialSensor)) state_.gyro_rate_rad_s = fb.inertial.heading_rate * kCentiDegToRad;

  state_.battery_v = b.battery / 10.0;
  state_.charging = charging_state(b.charger);
  state_.battery_level = battery_level(state_.battery_v, config_.battery_low_v, config_.battery_dangerous_v);
  state_.bumper = b.bumper;
  state_.cliff = b.cliff;
  state_.wheel_drop = b.wheel_drop;
  state_.buttons = b.buttons;
  state_.overcurrent = b.overcurrent;
  state_.last_feedback = now;
  ++state_.feedback_frames;
  // The vendor's rhythm: one setpoint per feedback frame.
  send_setpoint(now);
}

void KobukiBase::poll(Nanos now) {
  port_.maintain(now);
  const bool connected = port_.status().connected;
  if (connected && !was_connected_) on_connect(now);
  if (!connected && was_connected_) ++counters_.link_losses;
  was_connected_ = connected;
  state_.connected = connected;

  if (connected) {
    std::array<std::uint8_t, 256> buf;
    for (int i = 0; i < kMaxReadsPerPoll; ++i) {
      const std::size_t n = port_.read_some(buf);
      if (n == 0) break;
      finder_.push(std::span<const std::uint8_t>(buf.data(), n),
                   [&](std::span<const std::uint8_t> p) { on_payload(p, now); });
    }
    if (!version_answered_ && port_.status().connected &&
        now - last_version_request_ >= config_.version_retry) {
      request_versions(now);
    }
  }

  // The watchdog: the moment the setpoint goes stale, stop the base without waiting for the
  // next feedback frame (which may never come if the loop feeding us stalled).
  const bool stale = have_setpoint_ && now - setpoint_time_ > config_.watchdog;
  if (stale && !state_.watchdog_stopped) {
    ++state_.watchdog_stops;
    if (connected) send_setpoint(now);
  }
  state_.watchdog_stopped = stale;
  state_.streaming = state_.feedback_frames > 0 && now - state_.last_feedback <= config_.stream_timeout;
  update_status(now);
}

void KobukiBase::update_status(Nanos now) {
  char* s = state_.status;
  const std::size_t n = sizeof state_.status;
  if (!state_.connected) {
    const char* why = port_.status().last_error;
    std::snprintf(s, n, "serial port down: %s", why[0] != '\0' ? why : "not opened yet");
  } else if (!state_.streaming) {
    if (state_.feedback_frames == 0) {
      std::snprintf(s, n, "no feedback from the base yet (is it switched on?)");
    } else {
      std::snprintf(s, n, "no feedback from the base for %lld ms",
                    static_cast<long long>((now - state_.last_feedback) / kNanosPerMilli));
    }
  } else if (state_.firmware == FirmwareCheck::kUnsupported && !feedback_.firmware.known) {
    std::snprintf(s, n, "firmware version code %u (old 2-byte form) unknown: not driving", feedback_.firmware.raw);
  } else if (state_.firmware == FirmwareCheck::kUnsupported) {
    std::snprintf(s, n, "firmware %u.%u.%u unsupported (major must be 1): not driving",
                  state_.firmware_major, state_.firmware_minor, state_.firmware_patch);
  } else if (state_.firmware == FirmwareCheck::kPending) {
    std::snprintf(s, n, "waiting for the firmware version: not driving yet");
  } else if (state_.battery_level == BatteryLevel::kDangerous) {
    std::snprintf(s, n, "battery dangerously low: %d.%d V",
                  static_cast<int>(state_.battery_v), static_cast<int>(std::lround(state_.battery_v * 10)) % 10);
  } else if (const FeedbackCheckCounters& c = check_.counters(); c.refused() > 0) {
    std::snprintf(s, n, "%llu feedback frames refused as implausible (timestamp %llu, encoder %llu, gyro %llu, "
                  "heading range %llu, battery %llu)",
                  static_cast<unsigned long long>(c.refused()), static_cast<unsigned long long>(c.timestamp),
                  static_cast<unsigned long long>(c.encoder), static_cast<unsigned long long>(c.gyro),
                  static_cast<unsigned long long>(c.heading_range), static_cast<unsigned long long>(c.battery));
  } else {
    s[0] = '\0';
  }
}

}  // namespace commap::hal::kobuki
