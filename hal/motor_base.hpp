// The motor base interface: a velocity setpoint in, raw encoder and gyro samples and the base's
// safety and battery state out (it does not estimate pose: estimation/pose/ does). The Kobuki
// driver (hal/kobuki/kobuki_base.hpp) implements it over a SerialPort; the simulator can
// implement it directly. Time is passed in, so virtual time works.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "common/odometry_reading.hpp"
#include "hal/clock.hpp"

namespace commap::hal {

enum class ChargingState : std::uint8_t {
  kDischarging,
  kDockingCharged,
  kDockingCharging,
  kAdapterCharged,
  kAdapterCharging,
  kUnknown,
};
enum class BatteryLevel : std::uint8_t { kNormal, kLow, kDangerous, kUnknown };

enum class FirmwareCheck : std::uint8_t {
  kPending,      // no version answer yet
  kOk,           // major version 1
  kUnsupported,  // another major version: the driver refuses to drive
};

struct BaseState {
  bool connected = false;      // the serial link is open
  bool streaming = false;      // feedback arrived within the last 0.2 s
  FirmwareCheck firmware = FirmwareCheck::kPending;
  std::uint8_t firmware_major = 0, firmware_minor = 0, firmware_patch = 0;
  std::uint8_t hardware_major = 0, hardware_minor = 0, hardware_patch = 0;
  std::uint32_t udid[3] = {};
  bool have_udid = false;

  OdometryReading odometry;    // the newest raw sample (take_odometry() hands over all of them)
  std::uint64_t odometry_samples = 0;  // samples published since start
  std::uint64_t odometry_dropped = 0;  // samples overwritten before take_odometry() took them
  double gyro_rate_rad_s = 0.0;

  double battery_v = 0.0;
  ChargingState charging = ChargingState::kUnknown;
  BatteryLevel battery_level = BatteryLevel::kUnknown;

  std::uint8_t bumper = 0, cliff = 0, wheel_drop = 0, buttons = 0, overcurrent = 0;
  bool watchdog_stopped = false;  // the setpoint went stale and the base was sent zero

  Nanos last_feedback = 0;
  std::uint64_t feedback_frames = 0;
  std::uint64_t commands_sent = 0;
  std::uint64_t watchdog_stops = 0;
  char status[384] = {};  // a one-line summary of what is wrong, empty when all is well
};

class MotorBase {
 public:
  virtual ~MotorBase() = default;
  // A fresh setpoint (m/s, rad/s; positive w turns left). Stale after 0.5 s.
  virtual void set_velocity(double v, double w, Nanos now) = 0;
  // Reads what the base sent, updates the state and sends what is due. Bounded, non-blocking.
  virtual void poll(Nanos now) = 0;
  // Moves the raw odometry samples published since the last call into `out`, oldest first, and
  // returns how many. Samples beyond the base's queue are dropped oldest first and counted in
  // BaseState::odometry_dropped; the encoders are absolute, so the next sample still carries
  // the whole motion.
  virtual std::size_t take_odometry(std::span<OdometryReading> out) = 0;
  virtual const BaseState& state() const = 0;
};

}  // namespace commap::hal
