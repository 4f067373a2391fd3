// libFuzzer target: the radio's datagram handling (hal/radio_frame.hpp). A datagram either
// decodes, and then re-encodes to exactly the same bytes, or is refused with a reason.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "hal/radio_frame.hpp"

using namespace commap::hal;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const DecodedFrame f = decode_radio_frame(std::span<const std::uint8_t>(data, size));
  if (f.error != FrameError::kNone) {
    if (!f.payload.empty()) std::abort();
    return 0;
  }
  if (f.payload.size() > kMaxRadioPayload || f.sender_id < 0 || f.sender_id > 0xffff) std::abort();
  std::array<std::uint8_t, kMaxRadioFrame> again{};
  const std::size_t n = encode_radio_frame(f.sender_id, f.payload, again);
  if (n != size || std::memcmp(again.data(), data, size) != 0) std::abort();
  return 0;
}
