// Kobuki framing: 0xAA 0x55 | LEN | payload | CS, where CS is the XOR of LEN and the payload,
// and the payload is a sequence of sub-payloads ID | SLEN | SLEN bytes. Pure functions over
// caller-owned buffers, shared by the driver, the emulator, kobuki-dump and the fuzz targets.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace commap::hal::kobuki {

inline constexpr std::uint8_t kHeader0 = 0xAA;
inline constexpr std::uint8_t kHeader1 = 0x55;
inline constexpr std::size_t kMaxPayload = 255;
inline constexpr std::size_t kFrameOverhead = 4;  // two header bytes, LEN, CS
inline constexpr std::size_t kMaxFrame = kMaxPayload + kFrameOverhead;

// XOR of LEN and every payload byte.
std::uint8_t checksum(std::uint8_t len, std::span<const std::uint8_t> payload);

// Writes a whole frame around payload into out. Returns the frame size, or 0 when the payload
// is longer than 255 bytes or out is too small.
std::size_t write_frame(std::span<const std::uint8_t> payload, std::span<std::uint8_t> out);

// A frame held by value (commands and emulator output are small; 259 bytes always fits).
struct FrameBuffer {
  std::array<std::uint8_t, kMaxFrame> bytes{};
  std::size_t size = 0;
  std::span<const std::uint8_t> span() const { return {bytes.data(), size}; }
};

// One sub-payload inside a payload: its ID and its SLEN body bytes.
struct SubPayload {
  std::uint8_t id = 0;
  std::span<const std::uint8_t> body;
};

// Walks the sub-payloads of a payload. next() stops (returns false) at the end, or when a
// header or body would run past the payload; ok() then tells whether the walk ended exactly
// at the end of the payload (the sub-payloads tile it) or at a truncated one.
class SubPayloadReader {
 public:
  explicit SubPayloadReader(std::span<const std::uint8_t> payload) : payload_(payload) {}
  bool next(SubPayload& out);
  bool ok() const { return !truncated_; }

 private:
  std::span<const std::uint8_t> payload_;
  std::size_t pos_ = 0;
  bool truncated_ = false;
};

// True when the sub-payloads tile the payload exactly and there is at least one.
bool payload_tiles(std::span<const std::uint8_t> payload);

}  // namespace commap::hal::kobuki
