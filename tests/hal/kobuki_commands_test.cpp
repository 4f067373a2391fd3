// Byte-exact encodings of every Kobuki command (expected bytes worked out by hand from the
// reference tables in ../shared/reference/kobuki.md), and their decoding on the emulator side.
#include <gtest/gtest.h>

#include <vector>

#include "hal/kobuki/commands.hpp"

namespace commap::hal::kobuki {
namespace {

std::vector<std::uint8_t> bytes(const FrameBuffer& f) { return {f.bytes.begin(), f.bytes.begin() + f.size}; }
using B = std::vector<std::uint8_t>;

TEST(KobukiCommands, BaseControlStraight) {
  EXPECT_EQ(bytes(encode(BaseControl{100, 0})), (B{0xAA, 0x55, 0x06, 0x01, 0x04, 0x64, 0x00, 0x00, 0x00, 0x67}));
}
TEST(KobukiCommands, BaseControlNegativeSpeedTurnInPlace) {
  EXPECT_EQ(bytes(encode(BaseControl{-100, 1})), (B{0xAA, 0x55, 0x06, 0x01, 0x04, 0x9C, 0xFF, 0x01, 0x00, 0x61}));
}
TEST(KobukiCommands, Sound) {
  EXPECT_EQ(sound_note(440.0), 826);  // 1 / (440 * 0.00000275) = 826.45
  EXPECT_EQ(bytes(encode(Sound{sound_note(440.0), 100})), (B{0xAA, 0x55, 0x05, 0x03, 0x03, 0x3A, 0x03, 0x64, 0x58}));
  EXPECT_EQ(sound_note(0.0), 0);
  EXPECT_EQ(sound_note(-5.0), 0);
  EXPECT_EQ(sound_note(1.0), 0);  // 363636 does not fit in 16 bits
}
TEST(KobukiCommands, SoundSequence) {
  EXPECT_EQ(bytes(encode(SoundSequence::kError)), (B{0xAA, 0x55, 0x03, 0x04, 0x01, 0x04, 0x02}));
  EXPECT_EQ(bytes(encode(SoundSequence::kOn)), (B{0xAA, 0x55, 0x03, 0x04, 0x01, 0x00, 0x06}));
}
TEST(KobukiCommands, RequestExtra) {
  const RequestExtra all{kExtraHardwareVersion | kExtraFirmwareVersion | kExtraUdid};
  EXPECT_EQ(bytes(encode(all)), (B{0xAA, 0x55, 0x04, 0x09, 0x02, 0x0B, 0x00, 0x04}));
}
TEST(KobukiCommands, GeneralPurposeOutputDefault) {
  EXPECT_EQ(bytes(encode(GeneralPurposeOutput{})), (B{0xAA, 0x55, 0x04, 0x0C, 0x02, 0xF0, 0x00, 0xFA}));
}
TEST(KobukiCommands, SetControllerGain) {
  const ControllerGain user{1, 100000, 100, 2000};
  EXPECT_EQ(bytes(encode(user)), (B{0xAA, 0x55, 0x0F, 0x0D, 0x0D, 0x01, 0xA0, 0x86, 0x01, 0x00, 0x64, 0x00,
                                    0x00, 0x00, 0xD0, 0x07, 0x00, 0x00, 0x9A}));
}
TEST(KobukiCommands, GetControllerGain) {
  EXPECT_EQ(bytes(encode(GetControllerGain{})), (B{0xAA, 0x55, 0x03, 0x0E, 0x01, 0x00, 0x0C}));
}

// The emulator reads commands back with decode_command: every encoding round-trips.
TEST(KobukiCommands, DecodeRoundTrip) {
  auto sub = [](const FrameBuffer& f) {
    return SubPayload{f.bytes[3], std::span<const std::uint8_t>(f.bytes.data() + 5, f.bytes[4])};
  };
  Command c;
  FrameBuffer f = encode(BaseControl{-321, 456});
  ASSERT_EQ(decode_command(sub(f), c), DecodeStatus::kOk);
  EXPECT_EQ(c.base_control.speed_mm_s, -321);
  EXPECT_EQ(c.base_control.radius_mm, 456);
  f = encode(ControllerGain{1, 0xDEADBEEF, 7, 8});
  ASSERT_EQ(decode_command(sub(f), c), DecodeStatus::kOk);
  EXPECT_EQ(c.gain.p, 0xDEADBEEFu);
  EXPECT_EQ(c.gain.d, 8u);
  f = encode(RequestExtra{kExtraUdid});
  ASSERT_EQ(decode_command(sub(f), c), DecodeStatus::kOk);
  EXPECT_EQ(c.request_extra.flags, kExtraUdid);
}

TEST(KobukiCommands, DecodeRejectsWrongLengthsAndUnknownIds) {
  const std::uint8_t body[5] = {1, 2, 3, 4, 5};
  Command c;
  EXPECT_EQ(decode_command({kCmdBaseControl, {body, 3}}, c), DecodeStatus::kMalformed);
  EXPECT_EQ(decode_command({kCmdBaseControl, {body, 5}}, c), DecodeStatus::kMalformed);
  EXPECT_EQ(decode_command({kCmdSetControllerGain, {body, 5}}, c), DecodeStatus::kMalformed);
  const std::uint8_t seq = 7;  // sound sequences go to 6
  EXPECT_EQ(decode_command({kCmdSoundSequence, {&seq, 1}}, c), DecodeStatus::kMalformed);
  EXPECT_EQ(decode_command({2, {body, 2}}, c), DecodeStatus::kUnknown);
}

}  // namespace
}  // namespace commap::hal::kobuki
