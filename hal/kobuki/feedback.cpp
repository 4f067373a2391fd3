// Decoding and encoding of Kobuki feedback sub-payloads (see feedback.hpp).
#include "hal/kobuki/feedback.hpp"

#include <cstring>

#include "hal/kobuki/bytes.hpp"

namespace commap::hal::kobuki {
namespace {

Version version_of(std::uint8_t id, const std::uint8_t* b, std::size_t n) {
  Version v;
  v.slen = static_cast<std::uint8_t>(n);
  if (n == 4) {
    v.raw = get_u32(b);
  } else {
    // The first firmwares sent a 2-byte code that is not a version number. kobuki_core 1.4.0
    // (packets/firmware.hpp, hardware.hpp) maps exactly these, and nothing else: firmware 123 =
    // 1.0.0, 10100 or 110 = 1.1.0, 10101 or 111 = 1.1.1; hardware 104 = 1.0.4. For any other
    // code the vendor leaves its version unset; here it is unknown (0.0.0, known = false).
    v.raw = get_u16(b);
    std::uint32_t mapped = 0;
    if (id == kFbFirmwareVersion) {
      if (v.raw == 123) mapped = version_raw(1, 0, 0);
      else if (v.raw == 10100 || v.raw == 110) mapped = version_raw(1, 1, 0);
      else if (v.raw == 10101 || v.raw == 111) mapped = version_raw(1, 1, 1);
    } else if (v.raw == 104) {
      mapped = version_raw(1, 0, 4);
    }
    v.known = mapped != 0;
    v.patch = static_cast<std::uint8_t>(mapped & 0xFF);
    v.minor = static_cast<std::uint8_t>((mapped >> 8) & 0xFF);
    v.major = static_cast<std::uint8_t>((mapped >> 16) & 0xFF);
    return v;
  }
  v.patch = static_cast<std::uint8_t>(v.raw & 0xFF);
  v.minor = static_cast<std::uint8_t>((v.raw >> 8) & 0xFF);
  v.major = static_cast<std::uint8_t>((v.raw >> 16) & 0xFF);
  return v;
}

}  // namespace

DecodeStatus decode_feedback(const SubPayload& s, Feedback& out) {
  const std::uint8_t* b = s.body.data();
  const std::size_t n = s.body.size();
  switch (s.id) {
    case kFbBasicSensorData: {
      if (n != 15) return DecodeStatus::kMalformed;
      BasicSensorData& d = out.basic;
      d.timestamp_ms = get_u16(b);
      d.bumper = b[2];
      d.wheel_drop = b[3];
      d.cliff = b[4];
      d.left_encoder = get_u16(b + 5);
      d.right_encoder = get_u16(b + 7);
      d.left_pwm = static_cast<std::int8_t>(b[9]);
      d.right_pwm = static_cast<std::int8_t>(b[10]);
      d.buttons = b[11];
      d.charger = b[12];
      d.battery = b[13];
      d.overcurrent = b[14];
      break;
    }
    case kFbDockingIr:
      if (n != 3) return DecodeStatus::kMalformed;
      out.dock_ir = {b[0], b[1], b[2]};
      break;
    case kFbInertialSensor:
      if (n != 7) return DecodeStatus::kMalformed;
      out.inertial.heading = get_i16(b);
      out.inertial.heading_rate = get_i16(b + 2);
      out.inertial.unused = {b[4], b[5], b[6]};
      break;
    case kFbCliff:
      if (n != 6) return DecodeStatus::kMalformed;
      out.cliff = {get_u16(b), get_u16(b + 2), get_u16(b + 4)};
      break;
    case kFbCurrent:
      if (n != 2) return DecodeStatus::kMalformed;
      out.current = {b[0], b[1]};
      break;
    case kFbHardwareVersion:
    case kFbFirmwareVersion:
      if (n != 4 && n != 2) return DecodeStatus::kMalformed;
      (s.id == kFbHardwareVersion ? out.hardware : out.firmware) = version_of(s.id, b, n);
      break;
    case kFbRawGyro: {
      // 2 + 6N bytes, count == 3N, 1 <= N <= the firmware's own buffer. kobuki_core refuses a
      // block shorter than 4 bytes (ThreeAxisGyro's minimum length), so an empty one too.
      if (n < 2 || (n - 2) % 6 != 0) return DecodeStatus::kMalformed;
      const std::size_t samples = (n - 2) / 6;
      if (samples == 0 || b[1] != 3 * samples || samples > kMaxGyroSamples) return DecodeStatus::kMalformed;
      RawGyro& g = out.gyro;
      g.frame_id = b[0];
      g.count = b[1];
      g.samples = static_cast<std::uint8_t>(samples);
      for (std::size_t i = 0; i < samples; ++i) {
        const std::uint8_t* q = b + 2 + 6 * i;
        g.sample[i] = {get_i16(q), get_i16(q + 2), get_i16(q + 4)};
      }
      break;
    }
    case kFbGeneralPurposeInput:
      if (n != 16) return DecodeStatus::kMalformed;
      out.gpi.digital = get_u16(b);
      for (std::size_t i = 0; i < 4; ++i) out.gpi.analog[i] = get_u16(b + 2 + 2 * i);
      for (std::size_t i = 0; i < 3; ++i) out.gpi.unused[i] = get_u16(b + 10 + 2 * i);
      break;
    case kFbUdid:
      if (n != 12) return DecodeStatus::kMalformed;
      out.udid = {get_u32(b), get_u32(b + 4), get_u32(b + 8)};
      break;
    case kFbControllerInfo:
      if (n != 13) return DecodeStatus::kMalformed;
      out.controller = {b[0], get_u32(b + 1), get_u32(b + 5), get_u32(b + 9)};
      break;
    default:
      return DecodeStatus::kUnknown;
  }
  out.present |= 1u << s.id;
  return DecodeStatus::kOk;
}

PayloadCounts decode_payload(std::span<const std::uint8_t> payload, Feedback& out) {
  PayloadCounts c;
  out.present = 0;
  SubPayloadReader r(payload);
  SubPayload s;
  while (r.next(s)) {
    switch (decode_feedback(s, out)) {
      case DecodeStatus::kOk: ++c.ok; break;
      case DecodeStatus::kMalformed: ++c.malformed; break;
      case DecodeStatus::kUnknown: ++c.unknown; break;
    }
  }
  c.truncated = !r.ok();
  return c;
}

bool PayloadBuilder::append_raw(std::uint8_t id, std::span<const std::uint8_t> body) {
  if (body.size() > 255 || size + 2 + body.size() > bytes.size()) return false;
  bytes[size] = id;
  bytes[size + 1] = static_cast<std::uint8_t>(body.size());
  if (!body.empty()) std::memcpy(bytes.data() + size + 2, body.data(), body.size());
  size += 2 + body.size();
  return true;
}

bool PayloadBuilder::append(std::uint8_t id, const Feedback& fb) {
  std::uint8_t b[64] = {};
  std::size_t n = 0;
  switch (id) {
    case kFbBasicSensorData: {
      const BasicSensorData& d = fb.basic;
      put_u16(b, d.timestamp_ms);
      b[2] = d.bumper;
      b[3] = d.wheel_drop;
      b[4] = d.cliff;
      put_u16(b + 5, d.left_encoder);
      put_u16(b + 7, d.right_encoder);
      b[9] = static_cast<std::uint8_t>(d.left_pwm);
      b[10] = static_cast<std::uint8_t>(d.right_pwm);
      b[11] = d.buttons;
      b[12] = d.charger;
      b[13] = d.battery;
      b[14] = d.overcurrent;
      n = 15;
      break;
    }
    case kFbDockingIr:
      b[0] = fb.dock_ir.right; b[1] = fb.dock_ir.central; b[2] = fb.dock_ir.left;
      n = 3;
      break;
    case kFbInertialSensor:
      put_i16(b, fb.inertial.heading);
      put_i16(b + 2, fb.inertial.heading_rate);
      b[4] = fb.inertial.unused[0]; b[5] = fb.inertial.unused[1]; b[6] = fb.inertial.unused[2];
      n = 7;
      break;
    case kFbCliff:
      put_u16(b, fb.cliff.right); put_u16(b + 2, fb.cliff.centre); put_u16(b + 4, fb.cliff.left);
      n = 6;
      break;
    case kFbCurrent:
      b[0] = fb.current.left; b[1] = fb.current.right;
      n = 2;
      break;
    case kFbHardwareVersion:
    case kFbFirmwareVersion: {
      const Version& v = id == kFbHardwareVersion ? fb.hardware : fb.firmware;
      if (v.slen == 2) { put_u16(b, static_cast<std::uint16_t>(v.raw)); n = 2; }
      else { put_u32(b, v.raw); n = 4; }
      break;
    }
    case kFbRawGyro: {
      const RawGyro& g = fb.gyro;
      if (g.samples > kMaxGyroSamples) return false;
      b[0] = g.frame_id;
      b[1] = static_cast<std::uint8_t>(3 * g.samples);
      for (std::size_t i = 0; i < g.samples; ++i) {
        put_i16(b + 2 + 6 * i, g.sample[i].x);
        put_i16(b + 4 + 6 * i, g.sample[i].y);
        put_i16(b + 6 + 6 * i, g.sample[i].z);
      }
      n = 2 + 6 * g.samples;
      break;
    }
    case kFbGeneralPurposeInput:
      put_u16(b, fb.gpi.digital);
      for (std::size_t i = 0; i < 4; ++i) put_u16(b + 2 + 2 * i, fb.gpi.analog[i]);
      for (std::size_t i = 0; i < 3; ++i) put_u16(b + 10 + 2 * i, fb.gpi.unused[i]);
      n = 16;
      break;
    case kFbUdid:
      put_u32(b, fb.udid.udid0); put_u32(b + 4, fb.udid.udid1); put_u32(b + 8, fb.udid.udid2);
      n = 12;
      break;
    case kFbControllerInfo:
      b[0] = fb.controller.type;
      put_u32(b + 1, fb.controller.p); put_u32(b + 5, fb.controller.i); put_u32(b + 9, fb.controller.d);
      n = 13;
      break;
    default:
      return false;
  }
  return append_raw(id, std::span<const std::uint8_t>(b, n));
}

FrameBuffer PayloadBuilder::frame() const {
  FrameBuffer f;
  f.size = write_frame(span(), f.bytes);
  return f;
}

}  // namespace commap::hal::kobuki
