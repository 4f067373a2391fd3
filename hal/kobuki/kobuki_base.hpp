// The Kobuki base driver: a MotorBase over any SerialPort. It finds and decodes feedback frames,
// keeps odometry (estimation/pose), battery and safety state, checks the firmware version, and
// resends the Base Control setpoint once per feedback frame, zeroed by a 0.5 s watchdog.
#pragma once

#include <cstdint>

#include "estimation/pose/odometry.hpp"
#include "hal/clock.hpp"
#include "hal/kobuki/commands.hpp"
#include "hal/kobuki/feedback.hpp"
#include "hal/kobuki/frame_finder.hpp"
#include "hal/motor_base.hpp"
#include "hal/pose/odometry_sample.hpp"
#include "hal/serial_port.hpp"

namespace commap::hal::kobuki {

struct KobukiBaseConfig {
  Nanos watchdog = 500 * kNanosPerMilli;         // a setpoint older than this is replaced by zero
  Nanos stream_timeout = 200 * kNanosPerMilli;   // no feedback for this long: not streaming
  Nanos version_retry = 1000 * kNanosPerMilli;   // Request Extra again until answered
  // Feedback resuming after a silence this long may come from a rebooted base (switched off and
  // on with the USB link up): its counters restarted, so odometry is re-based and the version
  // asked again. Shorter silences keep the counters, which carry the motion across the gap.
  Nanos resync_gap = 1000 * kNanosPerMilli;
  std::uint16_t gpo = kGpoDefault;               // the General Purpose Output register, sent at start
  bool use_gyro = true;                          // heading from the gyro (the vendor's default)
  estimation::OdometryConfig odometry;
  // Battery thresholds (the vendor's: full 16.5 V, low 14.0 V, dangerous 13.2 V).
  double battery_low_v = 14.0;
  double battery_dangerous_v = 13.2;
};

struct KobukiCounters {
  std::uint64_t subpayloads_ok = 0;
  std::uint64_t malformed_subpayloads = 0;
  std::uint64_t unknown_subpayloads = 0;
  std::uint64_t write_failures = 0;
  std::uint64_t version_requests = 0;
  std::uint64_t link_losses = 0;
  std::uint64_t resyncs = 0;  // feedback resumed after resync_gap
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
  void reset_odometry(const estimation::Pose2& pose = {}) override;
  const BaseState& state() const override { return state_; }

  // Sends any other command frame now (sound, gains...). False when the port refused it.
  bool send(const FrameBuffer& frame);
  // The setpoint the watchdog lets through at `now` (zero when stale or not allowed to drive).
  BaseControl effective_setpoint(Nanos now) const;

  const FinderCounters& finder_counters() const { return finder_.counters(); }
  const KobukiCounters& counters() const { return counters_; }
  const Feedback& last_feedback() const { return feedback_; }
  std::uint64_t rejected_odometry_steps() const { return odometry_.rejected_steps(); }
  // The odometry as the dead-reckoning pose source takes it (hal/pose/odometry_pose_source.hpp):
  // the pose at the last feedback frame, stamped with the time that frame was polled.
  OdometrySample odometry_sample() const {
    return {state_.pose.x, state_.pose.y, state_.pose.theta, state_.last_feedback};
  }

 private:
  void on_connect(Nanos now);
  void request_versions(Nanos now);
  void on_payload(std::span<const std::uint8_t> payload, Nanos now);
  void send_setpoint(Nanos now);
  void update_status(Nanos now);

  SerialPort& port_;
  KobukiBaseConfig config_;
  FrameFinder finder_;
  Feedback feedback_;
  estimation::Odometry odometry_;
  BaseState state_;
  KobukiCounters counters_;

  BaseControl setpoint_;
  Nanos setpoint_time_ = 0;
  bool have_setpoint_ = false;
  bool was_connected_ = false;
  bool version_answered_ = false;
  Nanos last_version_request_ = 0;
};

}  // namespace commap::hal::kobuki
