// The radio frame: byte-exact header, round trip, and every malformed datagram refused.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "hal/radio_frame.hpp"

namespace commap::hal {
namespace {

TEST(RadioFrame, HeaderIsByteExactAndRoundTrips) {
  const std::vector<std::uint8_t> payload = {1, 2, 3};
  std::array<std::uint8_t, kMaxRadioFrame> buf{};
  const std::size_t n = encode_radio_frame(0x0102, payload, buf);
  ASSERT_EQ(n, 11u);
  const std::vector<std::uint8_t> expected = {'C', 'R', 1, 0, 0x02, 0x01, 3, 0, 1, 2, 3};
  EXPECT_EQ(std::vector<std::uint8_t>(buf.begin(), buf.begin() + n), expected);
  const DecodedFrame f = decode_radio_frame({buf.data(), n});
  EXPECT_EQ(f.error, FrameError::kNone);
  EXPECT_EQ(f.sender_id, 0x0102);
  EXPECT_EQ(std::vector<std::uint8_t>(f.payload.begin(), f.payload.end()), payload);
}

TEST(RadioFrame, MaximumPayloadFitsAndOneMoreIsRefused) {
  std::vector<std::uint8_t> payload(kMaxRadioPayload, 0xab);
  std::array<std::uint8_t, kMaxRadioFrame + 1> buf{};
  EXPECT_EQ(encode_radio_frame(1, payload, buf), kMaxRadioFrame);
  EXPECT_EQ(decode_radio_frame({buf.data(), kMaxRadioFrame}).error, FrameError::kNone);
  payload.push_back(0);
  EXPECT_EQ(encode_radio_frame(1, payload, buf), 0u);
  EXPECT_EQ(encode_radio_frame(-1, {}, buf), 0u);
  EXPECT_EQ(encode_radio_frame(0x10000, {}, buf), 0u);
  std::array<std::uint8_t, 9> small{};
  EXPECT_EQ(encode_radio_frame(1, std::vector<std::uint8_t>(2, 0), small), 0u);
}

TEST(RadioFrame, MalformedDatagramsAreRefused) {
  std::array<std::uint8_t, 64> buf{};
  const std::vector<std::uint8_t> payload = {9, 9, 9, 9};
  const std::size_t n = encode_radio_frame(7, payload, buf);
  auto with = [&](std::size_t i, std::uint8_t v) {
    auto b = buf;
    b[i] = v;
    return decode_radio_frame({b.data(), n}).error;
  };
  EXPECT_EQ(decode_radio_frame({buf.data(), 7}).error, FrameError::kTooShort);
  EXPECT_EQ(with(0, 'X'), FrameError::kBadMagic);
  EXPECT_EQ(with(2, 2), FrameError::kBadVersion);
  EXPECT_EQ(with(3, 1), FrameError::kBadReserved);
  EXPECT_EQ(with(6, 5), FrameError::kLengthMismatch);
  EXPECT_EQ(decode_radio_frame({buf.data(), n - 1}).error, FrameError::kLengthMismatch);
  EXPECT_EQ(with(7, 0xff), FrameError::kTooLarge);
  EXPECT_EQ(decode_radio_frame({buf.data(), n}).error, FrameError::kNone);
}

}  // namespace
}  // namespace commap::hal
