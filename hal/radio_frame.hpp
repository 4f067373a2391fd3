// The radio's datagram format, shared by the UDP radio and the simulated medium's tests: an
// 8-byte header naming the sender, then the payload. Pure functions over caller buffers.
//   offset 0: 'C' 'R'   magic
//   offset 2: u8        version (1)
//   offset 3: u8        reserved, 0
//   offset 4: u16 LE    sender robot id
//   offset 6: u16 LE    payload length N (<= kMaxRadioPayload); the datagram is exactly 8 + N
//   offset 8: N bytes   payload (the firmware's wire protocol, authenticated there)
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/radio.hpp"

namespace commap::hal {

inline constexpr std::size_t kRadioHeaderBytes = 8;
inline constexpr std::size_t kMaxRadioFrame = kRadioHeaderBytes + kMaxRadioPayload;
inline constexpr std::uint8_t kRadioVersion = 1;

enum class FrameError {
  kNone,
  kTooShort,       // under the 8-byte header
  kBadMagic,
  kBadVersion,
  kBadReserved,
  kLengthMismatch, // payload length field differs from the bytes that follow
  kTooLarge,       // payload over kMaxRadioPayload
};
const char* describe(FrameError e);

// Writes header + payload into out; returns the frame size, or 0 when the payload is too large,
// the sender id does not fit 16 bits, or out is too small.
std::size_t encode_radio_frame(int sender_id, std::span<const std::uint8_t> payload,
                               std::span<std::uint8_t> out);

struct DecodedFrame {
  FrameError error = FrameError::kNone;
  int sender_id = -1;
  std::span<const std::uint8_t> payload;  // points into the datagram
};
DecodedFrame decode_radio_frame(std::span<const std::uint8_t> datagram);

}  // namespace commap::hal
