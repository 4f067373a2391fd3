// The Kobuki base driver: a MotorBase over any SerialPort. It finds and decodes feedback frames,
// checks each frame's plausibility (a corrupted frame can pass the 8-bit checksum), publishes
// raw encoder and gyro samples, keeps battery and safety state, checks the firmware version, and
// resends the Base Control setpoint once per feedback frame, zeroed by a 0.5 s watchdog.
#pragma once

#include <cstdint>

#include "common/ring_buffer.hpp"
#include "hal/clock.hpp"
#include "hal/kobuki/commands.hpp"
#include "hal/kobuki/feedback.hpp"
#include "hal/kobuki/feedback_check.hpp"
#include "hal/kobuki/frame_finder.hpp"
#include "hal/motor_base.hpp"
#include "hal/serial_port.hpp"

namespace commap::hal::kobuki {

struct KobukiBaseConfig {
  Nanos watchdog = 500 * kNanosPerMilli;         // a setpoint older than this is replaced by zero
  Nanos stream_timeout = 200 * kNanosPerMilli;   // no feedback for this long: not streaming
  Nanos version_retry = 1000 * kNanosPerMilli;   // Request Extra again until answered
  // Feedback resuming after a silence this long may come from a rebooted base (switched off and
  // on with the USB link up): the version is asked again. Up to bridge_gap the counters are kept
  // and carry the motion across the gap, unless the frames after it do not follow the last one
  // (FeedbackCheck: a base that restarted its clock and counters is a chain, a new reference).
  // After a longer silence the next sample is a new reference (`rebase`) whatever it says: the
  // 16-bit wheel counters cover 2.79 m, 3.47 s at the base's 0.7 m/s + 15 %, and the odometry's
  // own bound (estimation::OdometryConfig::max_bridged_gap_s) is 2.5 s.
  Nanos resync_gap = 1000 * kNanosPerMilli;
  Nanos bridge_gap = 2500 * kNanosPerMilli;
  std::uint16_t gpo = kGpoDefault;               // the General Purpose Output register, sent at start
  bool use_gyro = true;                          // heading from the gyro (the vendor's default)
  // Battery thresholds (the vendor's: full 16.5 V, low 14.0 V, dangerous 13.2 V).
  double battery_low_v = 14.0;
  double battery_dangerous_v = 13.2;
  // Plausibility of each frame with Basic Sensor Data before it is used (feedback_check.hpp).
  FeedbackCheckConfig check;
};

struct KobukiCounters {
  std::uint64_t subpayloads_ok = 0;
  std::uint64_t malformed_subpayloads = 0;
  std::uint64_t unknown_subpayloads = 0;
  std::uint64_t write_failures = 0;
  std::uint64_t version_requests = 0;
  std::uint64_t link_losses = 0;
  std::uint64_t resyncs = 0;  // feedback resumed after resync_gap
  std::uint64_t gap_rebases = 0;  // ... after bridge_gap: a new reference
};

// The battery level for a voltage (kUnknown when v is not positive).
BatteryLevel battery_level(double volts, double low_v, double dangerous_v);
// The charging state for the Basic Sensor Data charger byte.
ChargingState charging_state(std::uint8_t charger);

class KobukiBase final : public MotorBase {
 public:
  explicit KobukiBase(SerialPort& port, const KobukiBaseConfig& config = {});

  void set_velocity(double v, double w, Nanos now) override;
  void poll(Nanos now) override;
  std::size_t take_odometry(std::span<OdometryReading> out) override;
  const BaseState& state() const override { return state_; }

  // Sends any other command frame now (sound, gains...). False when the port refused it.
  bool send(const FrameBuffer& frame);
  // The setpoint the watchdog lets through at `now` (zero when stale or not allowed to drive).
  BaseControl effective_setpoint(Nanos now) const;

  const FinderCounters& finder_counters() const { return finder_.counters(); }
  const KobukiCounters& counters() const { return counters_; }
  // Frames that passed the checksum but were refused as implausible, per reason.
  const FeedbackCheckCounters& check_counters() const { return check_.counters(); }
  const Feedback& last_feedback() const { return feedback_; }
  // Samples queued between take_odometry() calls (a second of feedback at 50 Hz).
  static constexpr std::size_t kOdometryQueue = 64;

 private:
  void on_connect(Nanos now);
  void request_versions(Nanos now);
  void on_payload(std::span<const std::uint8_t> payload, Nanos now);
  void publish_odometry(const Feedback& fb, Nanos now);
  void send_setpoint(Nanos now);
  void update_status(Nanos now);

  SerialPort& port_;
  KobukiBaseConfig config_;
  FrameFinder finder_;
  FeedbackCheck check_;
  std::uint64_t chain_rebases_seen_ = 0;
  Feedback feedback_;
  RingBuffer<OdometryReading, kOdometryQueue, WhenFull::kDropOldest> odometry_;
  bool rebase_next_ = true;  // the next sample starts a new reference (connect, resync)
  BaseState state_;
  KobukiCounters counters_;

  BaseControl setpoint_;
  Nanos setpoint_time_ = 0;
  bool have_setpoint_ = false;
  bool have_frame_ = false;   // a frame with Basic Sensor Data came since connect
  Nanos last_frame_ = 0;      // when the last one came (accepted or refused)
  bool was_connected_ = false;
  bool version_answered_ = false;
  Nanos last_version_request_ = 0;
};

}  // namespace commap::hal::kobuki
