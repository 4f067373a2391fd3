// Decoding of every Kobuki feedback sub-payload from hand-written bytes (laid out from the
// reference tables), the bounds on every length and count, and the encoder the emulator uses.
#include <gtest/gtest.h>

#include <vector>

#include "hal/kobuki/feedback.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal::kobuki {
namespace {

// A typical streamed payload, LEN 77: IDs 1, 3, 4, 5, 6, 13 (2 samples) and 16.
const std::vector<std::uint8_t> kStreamPayload = {
    0x01, 0x0F, 0x10, 0x27, 0x01, 0x02, 0x04, 0x34, 0x12, 0xFE, 0xFF, 0x05, 0xFB, 0x01, 0x06, 0xA2, 0x02,
    0x03, 0x03, 0x01, 0x02, 0x04,
    0x04, 0x07, 0x9C, 0xFF, 0x2C, 0x01, 0x00, 0x00, 0x00,
    0x05, 0x06, 0x10, 0x0A, 0x20, 0x0A, 0x30, 0x0A,
    0x06, 0x02, 0x05, 0x07,
    0x0D, 0x0E, 0x07, 0x06, 0x01, 0x00, 0x02, 0x00, 0x03, 0x00, 0xFF, 0xFF, 0xFE, 0xFF, 0xFD, 0xFF,
    0x10, 0x10, 0x0F, 0x00, 0x00, 0x01, 0x00, 0x02, 0x00, 0x03, 0xFF, 0x0F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
};

TEST(KobukiFeedback, StreamedPayloadDecodesEveryField) {
  ASSERT_EQ(kStreamPayload.size(), 77u);
  Feedback fb;
  const PayloadCounts c = decode_payload(kStreamPayload, fb);
  EXPECT_EQ(c.ok, 7u);
  EXPECT_EQ(c.malformed + c.unknown, 0u);
  EXPECT_FALSE(c.truncated);
  for (std::uint8_t id : {1, 3, 4, 5, 6, 13, 16}) EXPECT_TRUE(fb.has(id)) << int(id);
  EXPECT_FALSE(fb.has(kFbFirmwareVersion));
  const BasicSensorData& b = fb.basic;
  EXPECT_EQ(b.timestamp_ms, 10000);
  EXPECT_EQ(b.bumper, 0x01);
  EXPECT_EQ(b.wheel_drop, 0x02);
  EXPECT_EQ(b.cliff, 0x04);
  EXPECT_EQ(b.left_encoder, 0x1234);
  EXPECT_EQ(b.right_encoder, 0xFFFE);
  EXPECT_EQ(b.left_pwm, 5);
  EXPECT_EQ(b.right_pwm, -5);
  EXPECT_EQ(b.buttons, 0x01);
  EXPECT_EQ(b.charger, 6);
  EXPECT_EQ(b.battery, 162);
  EXPECT_EQ(b.overcurrent, 0x02);
  EXPECT_EQ(fb.dock_ir.right, 1);
  EXPECT_EQ(fb.dock_ir.central, 2);
  EXPECT_EQ(fb.dock_ir.left, 4);
  EXPECT_EQ(fb.inertial.heading, -100);
  EXPECT_EQ(fb.inertial.heading_rate, 300);
  EXPECT_EQ(fb.cliff.right, 2576);
  EXPECT_EQ(fb.cliff.centre, 2592);
  EXPECT_EQ(fb.cliff.left, 2608);
  EXPECT_EQ(fb.current.left, 5);
  EXPECT_EQ(fb.current.right, 7);
  EXPECT_EQ(fb.gyro.frame_id, 7);
  EXPECT_EQ(fb.gyro.count, 6);
  ASSERT_EQ(fb.gyro.samples, 2);
  EXPECT_EQ(fb.gyro.sample[0].x, 1);
  EXPECT_EQ(fb.gyro.sample[0].y, 2);
  EXPECT_EQ(fb.gyro.sample[0].z, 3);
  EXPECT_EQ(fb.gyro.sample[1].x, -1);
  EXPECT_EQ(fb.gyro.sample[1].y, -2);
  EXPECT_EQ(fb.gyro.sample[1].z, -3);
  EXPECT_EQ(fb.gpi.digital, 0x000F);
  EXPECT_EQ(fb.gpi.analog[0], 0x0100);
  EXPECT_EQ(fb.gpi.analog[3], 0x0FFF);
}

TEST(KobukiFeedback, RequestedSubPayloads) {
  const std::vector<std::uint8_t> p = {
      0x0A, 0x04, 0x04, 0x00, 0x01, 0x00,                                      // hardware 1.0.4
      0x0B, 0x04, 0x00, 0x02, 0x01, 0x00,                                      // firmware 1.2.0
      0x13, 0x0C, 0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0xEF, 0xBE, 0xAD, 0xDE,  // UDID
      0x15, 0x0D, 0x01, 0xA0, 0x86, 0x01, 0x00, 0x64, 0x00, 0x00, 0x00, 0xD0, 0x07, 0x00, 0x00,
  };
  Feedback fb;
  const PayloadCounts c = decode_payload(p, fb);
  EXPECT_EQ(c.ok, 4u);
  EXPECT_EQ(fb.hardware.major, 1);
  EXPECT_EQ(fb.hardware.minor, 0);
  EXPECT_EQ(fb.hardware.patch, 4);
  EXPECT_EQ(fb.hardware.raw, 0x00010004u);
  EXPECT_EQ(fb.firmware.major, 1);
  EXPECT_EQ(fb.firmware.minor, 2);
  EXPECT_EQ(fb.firmware.patch, 0);
  EXPECT_EQ(fb.udid.udid0, 1u);
  EXPECT_EQ(fb.udid.udid1, 2u);
  EXPECT_EQ(fb.udid.udid2, 0xDEADBEEFu);
  EXPECT_EQ(fb.controller.type, 1);
  EXPECT_EQ(fb.controller.p, 100000u);
  EXPECT_EQ(fb.controller.i, 100u);
  EXPECT_EQ(fb.controller.d, 2000u);
}

TEST(KobukiFeedback, OldTwoByteVersion) {
  const std::uint8_t body[2] = {104, 0};  // the first firmwares: decimal 104 = 1.0.4
  Feedback fb;
  ASSERT_EQ(decode_feedback({kFbHardwareVersion, {body, 2}}, fb), DecodeStatus::kOk);
  EXPECT_EQ(fb.hardware.major, 1);
  EXPECT_EQ(fb.hardware.minor, 0);
  EXPECT_EQ(fb.hardware.patch, 4);
  EXPECT_TRUE(fb.hardware.known);
}

// The old 2-byte firmware codes map exactly as kobuki_core 1.4.0 maps them (they are not
// decimal digits: 10100 read as digits was 101.0.0, refused as unsupported).
TEST(KobukiFeedback, OldTwoByteFirmwareCodesFollowTheVendor) {
  const struct { std::uint16_t code; std::uint8_t major, minor, patch; } mapped[] = {
      {123, 1, 0, 0}, {10100, 1, 1, 0}, {110, 1, 1, 0}, {10101, 1, 1, 1}, {111, 1, 1, 1}};
  for (const auto& m : mapped) {
    const std::uint8_t body[2] = {static_cast<std::uint8_t>(m.code & 0xFF), static_cast<std::uint8_t>(m.code >> 8)};
    Feedback fb;
    ASSERT_EQ(decode_feedback({kFbFirmwareVersion, {body, 2}}, fb), DecodeStatus::kOk) << m.code;
    EXPECT_TRUE(fb.firmware.known) << m.code;
    EXPECT_EQ(fb.firmware.major, m.major) << m.code;
    EXPECT_EQ(fb.firmware.minor, m.minor) << m.code;
    EXPECT_EQ(fb.firmware.patch, m.patch) << m.code;
    EXPECT_EQ(fb.firmware.raw, m.code);
    EXPECT_EQ(fb.firmware.slen, 2);
  }
  // Codes the vendor does not map (104 is a hardware code; 10102 never existed): unknown.
  for (const std::uint16_t code : {std::uint16_t{104}, std::uint16_t{10102}, std::uint16_t{0}, std::uint16_t{65535}}) {
    const std::uint8_t body[2] = {static_cast<std::uint8_t>(code & 0xFF), static_cast<std::uint8_t>(code >> 8)};
    Feedback fb;
    ASSERT_EQ(decode_feedback({kFbFirmwareVersion, {body, 2}}, fb), DecodeStatus::kOk) << code;
    EXPECT_FALSE(fb.firmware.known) << code;
    EXPECT_EQ(fb.firmware.major, 0) << code;
    EXPECT_EQ(fb.firmware.raw, code);
  }
  // The hardware version maps only 104; firmware codes mean nothing there.
  const std::uint8_t hw[2] = {0x74, 0x27};  // 10100
  Feedback fb;
  ASSERT_EQ(decode_feedback({kFbHardwareVersion, {hw, 2}}, fb), DecodeStatus::kOk);
  EXPECT_FALSE(fb.hardware.known);
  // The 4-byte layout is always known.
  const std::uint8_t four[4] = {4, 1, 1, 0};
  ASSERT_EQ(decode_feedback({kFbFirmwareVersion, {four, 4}}, fb), DecodeStatus::kOk);
  EXPECT_TRUE(fb.firmware.known);
  EXPECT_EQ(fb.firmware.major, 1);
  EXPECT_EQ(fb.firmware.minor, 1);
  EXPECT_EQ(fb.firmware.patch, 4);
}

TEST(KobukiFeedback, GyroCountBoundedBySlenAndCapacity) {
  std::vector<std::uint8_t> body(2 + 6 * 9, 0);
  Feedback fb;
  auto with = [&](std::size_t slen, std::uint8_t count) {
    body[1] = count;
    return decode_feedback({kFbRawGyro, {body.data(), slen}}, fb);
  };
  EXPECT_EQ(with(2 + 6 * 3, 9), DecodeStatus::kOk);
  EXPECT_EQ(fb.gyro.samples, 3);
  EXPECT_EQ(with(2 + 6 * 8, 24), DecodeStatus::kOk);  // the firmware's maximum
  EXPECT_EQ(fb.gyro.samples, 8);
  EXPECT_EQ(with(2 + 6 * 9, 27), DecodeStatus::kMalformed);  // consistent but over capacity
  EXPECT_EQ(with(2 + 6 * 2, 9), DecodeStatus::kMalformed);   // count says 3 samples, SLEN 2
  EXPECT_EQ(with(2 + 6 * 3, 6), DecodeStatus::kMalformed);   // count says 2 samples, SLEN 3
  EXPECT_EQ(with(2 + 6 * 2 + 1, 6), DecodeStatus::kMalformed);  // SLEN not 2 + 6N
  EXPECT_EQ(with(1, 0), DecodeStatus::kMalformed);
  // An empty block (no samples) is refused, as kobuki_core refuses it, and leaves the last
  // good block in place.
  EXPECT_EQ(with(2, 0), DecodeStatus::kMalformed);
  EXPECT_EQ(fb.gyro.samples, 8);
  EXPECT_EQ(with(2, 255), DecodeStatus::kMalformed);  // the garbage count of the vendor's bug
}

// In a frame, the empty gyro block is counted as malformed and not reported as present.
TEST(KobukiFeedback, EmptyGyroBlockIsCountedAsMalformed) {
  PayloadBuilder pb;
  Feedback good;
  ASSERT_TRUE(pb.append(kFbBasicSensorData, good));
  const std::uint8_t empty[2] = {5, 0};
  ASSERT_TRUE(pb.append_raw(kFbRawGyro, {empty, 2}));
  Feedback fb;
  const PayloadCounts c = decode_payload(pb.span(), fb);
  EXPECT_EQ(c.ok, 1u);
  EXPECT_EQ(c.malformed, 1u);
  EXPECT_TRUE(fb.has(kFbBasicSensorData));
  EXPECT_FALSE(fb.has(kFbRawGyro));
}

TEST(KobukiFeedback, EveryKnownIdChecksItsLength) {
  const struct { std::uint8_t id; std::size_t slen; } kinds[] = {
      {1, 15}, {3, 3}, {4, 7}, {5, 6}, {6, 2}, {10, 4}, {11, 4}, {16, 16}, {19, 12}, {21, 13}};
  std::uint8_t body[32] = {};
  for (const auto& k : kinds) {
    Feedback fb;
    EXPECT_EQ(decode_feedback({k.id, {body, k.slen}}, fb), DecodeStatus::kOk) << int(k.id);
    EXPECT_EQ(decode_feedback({k.id, {body, k.slen + 1}}, fb), DecodeStatus::kMalformed) << int(k.id);
    EXPECT_EQ(decode_feedback({k.id, {body, k.slen - 1}}, fb), DecodeStatus::kMalformed) << int(k.id);
  }
  Feedback fb;
  EXPECT_EQ(decode_feedback({2, {body, 4}}, fb), DecodeStatus::kUnknown);
  EXPECT_EQ(decode_feedback({200, {body, 0}}, fb), DecodeStatus::kUnknown);
}

TEST(KobukiFeedback, PayloadCountsMalformedUnknownAndTruncated) {
  const std::vector<std::uint8_t> p = {
      0x06, 0x02, 0x05, 0x07,  // ok
      0x06, 0x01, 0x05,        // current with SLEN 1: malformed
      0x63, 0x02, 0x00, 0x00,  // unknown ID 99
      0x03, 0x05, 0x01,        // SLEN 5 runs past the payload: truncated
  };
  Feedback fb;
  const PayloadCounts c = decode_payload(p, fb);
  EXPECT_EQ(c.ok, 1u);
  EXPECT_EQ(c.malformed, 1u);
  EXPECT_EQ(c.unknown, 1u);
  EXPECT_TRUE(c.truncated);
  EXPECT_FALSE(fb.has(kFbDockingIr));
}

TEST(KobukiFeedback, BuilderReproducesHandWrittenBytes) {
  Feedback fb;
  ASSERT_EQ(decode_payload(kStreamPayload, fb).ok, 7u);
  PayloadBuilder b;
  for (std::uint8_t id : {1, 3, 4, 5, 6, 13, 16}) ASSERT_TRUE(b.append(id, fb));
  EXPECT_EQ(std::vector<std::uint8_t>(b.span().begin(), b.span().end()), kStreamPayload);
  const FrameBuffer f = b.frame();
  ASSERT_EQ(f.size, 81u);
  EXPECT_EQ(f.bytes[0], 0xAA);
  EXPECT_EQ(f.bytes[2], 77);
  EXPECT_EQ(f.bytes[80], checksum(77, kStreamPayload));
}

TEST(KobukiFeedback, DecodeDoesNotAllocate) {
  Feedback fb;
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  for (int i = 0; i < 100; ++i) (void)decode_payload(kStreamPayload, fb);
  EXPECT_EQ(wire.violations(), 0u);
}

}  // namespace
}  // namespace commap::hal::kobuki
