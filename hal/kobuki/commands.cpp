// Encoding and decoding of Kobuki command sub-payloads (see commands.hpp).
#include "hal/kobuki/commands.hpp"

#include <cmath>

#include "hal/kobuki/bytes.hpp"

namespace commap::hal::kobuki {
namespace {

// Frames a sub-payload id | slen | body, where body was written at p + 2 by the caller.
template <std::size_t N>
FrameBuffer frame_of(std::uint8_t (&p)[N]) {
  FrameBuffer f;
  f.size = write_frame(std::span<const std::uint8_t>(p, N), f.bytes);
  return f;
}

}  // namespace

std::uint16_t sound_note(double frequency_hz) {
  if (!(frequency_hz > 0.0)) return 0;
  const double note = 1.0 / (frequency_hz * 0.00000275);
  if (!(note < 65535.5)) return 0;
  return static_cast<std::uint16_t>(std::lround(note));
}

FrameBuffer encode(const BaseControl& c) {
  std::uint8_t p[6] = {kCmdBaseControl, 4};
  put_i16(p + 2, c.speed_mm_s);
  put_i16(p + 4, c.radius_mm);
  return frame_of(p);
}
FrameBuffer encode(const Sound& c) {
  std::uint8_t p[5] = {kCmdSound, 3};
  put_u16(p + 2, c.note);
  p[4] = c.duration_ms;
  return frame_of(p);
}
FrameBuffer encode(SoundSequence c) {
  std::uint8_t p[3] = {kCmdSoundSequence, 1, static_cast<std::uint8_t>(c)};
  return frame_of(p);
}
FrameBuffer encode(const RequestExtra& c) {
  std::uint8_t p[4] = {kCmdRequestExtra, 2};
  put_u16(p + 2, c.flags);
  return frame_of(p);
}
FrameBuffer encode(const GeneralPurposeOutput& c) {
  std::uint8_t p[4] = {kCmdGeneralPurposeOutput, 2};
  put_u16(p + 2, c.value);
  return frame_of(p);
}
FrameBuffer encode(const ControllerGain& c) {
  std::uint8_t p[15] = {kCmdSetControllerGain, 13, c.type};
  put_u32(p + 3, c.p);
  put_u32(p + 7, c.i);
  put_u32(p + 11, c.d);
  return frame_of(p);
}
FrameBuffer encode(const GetControllerGain&) {
  std::uint8_t p[3] = {kCmdGetControllerGain, 1, 0};
  return frame_of(p);
}

DecodeStatus decode_command(const SubPayload& s, Command& out) {
  const std::uint8_t* b = s.body.data();
  const std::size_t n = s.body.size();
  out.id = s.id;
  switch (s.id) {
    case kCmdBaseControl:
      if (n != 4) return DecodeStatus::kMalformed;
      out.base_control = {get_i16(b), get_i16(b + 2)};
      return DecodeStatus::kOk;
    case kCmdSound:
      if (n != 3) return DecodeStatus::kMalformed;
      out.sound = {get_u16(b), b[2]};
      return DecodeStatus::kOk;
    case kCmdSoundSequence:
      if (n != 1 || b[0] > 6) return DecodeStatus::kMalformed;
      out.sound_sequence = static_cast<SoundSequence>(b[0]);
      return DecodeStatus::kOk;
    case kCmdRequestExtra:
      if (n != 2) return DecodeStatus::kMalformed;
      out.request_extra.flags = get_u16(b);
      return DecodeStatus::kOk;
    case kCmdGeneralPurposeOutput:
      if (n != 2) return DecodeStatus::kMalformed;
      out.gpo.value = get_u16(b);
      return DecodeStatus::kOk;
    case kCmdSetControllerGain:
      if (n != 13) return DecodeStatus::kMalformed;
      out.gain = {b[0], get_u32(b + 1), get_u32(b + 5), get_u32(b + 9)};
      return DecodeStatus::kOk;
    case kCmdGetControllerGain:
      if (n != 1) return DecodeStatus::kMalformed;
      return DecodeStatus::kOk;
    default:
      return DecodeStatus::kUnknown;
  }
}

}  // namespace commap::hal::kobuki
