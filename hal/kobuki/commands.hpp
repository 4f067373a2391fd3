// Kobuki commands (host to base): the sub-payloads of ../shared/reference/kobuki.md, "Commands",
// encoded into whole frames (one sub-payload per frame, as the vendor driver sends them), and
// decoded again for the emulator. Pure functions, no allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/kobuki/frame.hpp"

namespace commap::hal::kobuki {

enum CommandId : std::uint8_t {
  kCmdBaseControl = 1,
  kCmdSound = 3,
  kCmdSoundSequence = 4,
  kCmdRequestExtra = 9,
  kCmdGeneralPurposeOutput = 12,
  kCmdSetControllerGain = 13,
  kCmdGetControllerGain = 14,
};

struct BaseControl {
  std::int16_t speed_mm_s = 0;
  std::int16_t radius_mm = 0;
};
struct Sound {
  std::uint16_t note = 0;  // 1 / (f * 0.00000275), see sound_note()
  std::uint8_t duration_ms = 0;
};
enum class SoundSequence : std::uint8_t {
  kOn = 0, kOff = 1, kRecharge = 2, kButton = 3, kError = 4, kCleaningStart = 5, kCleaningEnd = 6,
};
inline constexpr std::uint16_t kExtraHardwareVersion = 0x01;
inline constexpr std::uint16_t kExtraFirmwareVersion = 0x02;
inline constexpr std::uint16_t kExtraUdid = 0x08;
struct RequestExtra {
  std::uint16_t flags = 0;
};
// One register: keep its value and resend it whole. The vendor's default is 0x00F0.
inline constexpr std::uint16_t kGpoDefault = 0x00F0;
struct GeneralPurposeOutput {
  std::uint16_t value = kGpoDefault;
};
// Gains are x1000; type 0 factory, 1 user. Needs firmware 1.2.0 or later.
struct ControllerGain {
  std::uint8_t type = 0;
  std::uint32_t p = 0, i = 0, d = 0;
};
inline constexpr ControllerGain kFactoryGain{0, 100000, 100, 2000};
struct GetControllerGain {};

// The note value for a frequency in Hz (0 when f is not positive or the note does not fit).
std::uint16_t sound_note(double frequency_hz);

FrameBuffer encode(const BaseControl& c);
FrameBuffer encode(const Sound& c);
FrameBuffer encode(SoundSequence c);
FrameBuffer encode(const RequestExtra& c);
FrameBuffer encode(const GeneralPurposeOutput& c);
FrameBuffer encode(const ControllerGain& c);
FrameBuffer encode(const GetControllerGain& c);

// A decoded command sub-payload (the emulator's side). `id` says which member is valid.
struct Command {
  std::uint8_t id = 0;
  BaseControl base_control;
  Sound sound;
  SoundSequence sound_sequence = SoundSequence::kOn;
  RequestExtra request_extra;
  GeneralPurposeOutput gpo;
  ControllerGain gain;
};
enum class DecodeStatus { kOk, kMalformed, kUnknown };
// Decodes one command sub-payload; a known ID with the wrong SLEN is kMalformed.
DecodeStatus decode_command(const SubPayload& s, Command& out);

}  // namespace commap::hal::kobuki
