// Kobuki feedback (base to host): the sub-payloads of ../shared/reference/kobuki.md, "Feedback",
// decoded from and encoded into byte buffers. Every count is bounded by its SLEN and by the
// capacity here; a known ID whose SLEN or count does not match is malformed, never read past.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/kobuki/commands.hpp"
#include "hal/kobuki/frame.hpp"

namespace commap::hal::kobuki {

enum FeedbackId : std::uint8_t {
  kFbBasicSensorData = 1,
  kFbDockingIr = 3,
  kFbInertialSensor = 4,
  kFbCliff = 5,
  kFbCurrent = 6,
  kFbHardwareVersion = 10,
  kFbFirmwareVersion = 11,
  kFbRawGyro = 13,
  kFbGeneralPurposeInput = 16,
  kFbUdid = 19,
  kFbControllerInfo = 21,
};

struct BasicSensorData {
  std::uint16_t timestamp_ms = 0;
  std::uint8_t bumper = 0;      // 0x01 right, 0x02 centre, 0x04 left
  std::uint8_t wheel_drop = 0;  // 0x01 right, 0x02 left
  std::uint8_t cliff = 0;       // 0x01 right, 0x02 centre, 0x04 left
  std::uint16_t left_encoder = 0;
  std::uint16_t right_encoder = 0;
  std::int8_t left_pwm = 0;
  std::int8_t right_pwm = 0;
  std::uint8_t buttons = 0;
  std::uint8_t charger = 0;
  std::uint8_t battery = 0;  // 0.1 V
  std::uint8_t overcurrent = 0;
};
struct DockingIr {
  std::uint8_t right = 0, central = 0, left = 0;
};
struct InertialSensor {
  std::int16_t heading = 0;       // 0.01 deg
  std::int16_t heading_rate = 0;  // 0.01 deg/s
  std::array<std::uint8_t, 3> unused{};
};
struct CliffAdc {
  std::uint16_t right = 0, centre = 0, left = 0;
};
struct Current {
  std::uint8_t left = 0, right = 0;  // 10 mA
};
struct Version {
  std::uint32_t raw = 0;  // patch | minor << 8 | major << 16 (or the old 2-byte value)
  std::uint8_t slen = 4;
  std::uint8_t major = 0, minor = 0, patch = 0;
  // False for an old 2-byte code the vendor does not map (then major.minor.patch is 0.0.0).
  bool known = true;
};
// The firmware's gyro buffer holds 8 samples (ST_GYRO_MAX_DATA_SIZE = 3 * 8 in the vendor code).
inline constexpr std::size_t kMaxGyroSamples = 8;
struct GyroSample {
  std::int16_t x = 0, y = 0, z = 0;  // sensor axes; robot wx = -y, wy = x, wz = z
};
struct RawGyro {
  std::uint8_t frame_id = 0;
  std::uint8_t count = 0;  // 3 * samples
  std::uint8_t samples = 0;
  std::array<GyroSample, kMaxGyroSamples> sample{};
};
struct GeneralPurposeInput {
  std::uint16_t digital = 0;
  std::array<std::uint16_t, 4> analog{};
  std::array<std::uint16_t, 3> unused{};
};
struct Udid {
  std::uint32_t udid0 = 0, udid1 = 0, udid2 = 0;
};
using ControllerInfo = ControllerGain;

// The content of one feedback frame: `present` has bit (1 << id) set for each ID decoded.
struct Feedback {
  std::uint32_t present = 0;
  BasicSensorData basic;
  DockingIr dock_ir;
  InertialSensor inertial;
  CliffAdc cliff;
  Current current;
  Version hardware;
  Version firmware;
  RawGyro gyro;
  GeneralPurposeInput gpi;
  Udid udid;
  ControllerInfo controller;

  bool has(std::uint8_t id) const { return id < 32 && (present >> id) & 1u; }
};

// Decodes one feedback sub-payload into out (setting its present bit on success).
DecodeStatus decode_feedback(const SubPayload& s, Feedback& out);

struct PayloadCounts {
  std::uint32_t ok = 0, malformed = 0, unknown = 0;
  bool truncated = false;  // the sub-payloads did not tile the payload
};
// Decodes every sub-payload of a frame's payload; out.present is cleared first.
PayloadCounts decode_payload(std::span<const std::uint8_t> payload, Feedback& out);

// Appends the sub-payload of `id` from fb to a payload being built; false when it would not fit
// or fb cannot express it (gyro samples over capacity). Used by the emulator and the tests.
struct PayloadBuilder {
  std::array<std::uint8_t, kMaxPayload> bytes{};
  std::size_t size = 0;
  bool append(std::uint8_t id, const Feedback& fb);
  // Appends raw bytes as a sub-payload id | slen | body (for fault injection and tests).
  bool append_raw(std::uint8_t id, std::span<const std::uint8_t> body);
  std::span<const std::uint8_t> span() const { return {bytes.data(), size}; }
  FrameBuffer frame() const;
};

// Version as stored on the wire (SLEN 4 layout).
inline constexpr std::uint32_t version_raw(std::uint8_t major, std::uint8_t minor, std::uint8_t patch) {
  return static_cast<std::uint32_t>(patch) | (static_cast<std::uint32_t>(minor) << 8) |
         (static_cast<std::uint32_t>(major) << 16);
}

}  // namespace commap::hal::kobuki
