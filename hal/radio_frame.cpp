// Radio frame encode/decode with every field checked.
#include "hal/radio_frame.hpp"

#include <cstring>

#include "common/le_bytes.hpp"

namespace commap::hal {

const char* describe(FrameError e) {
  switch (e) {
    case FrameError::kNone: return "ok";
    case FrameError::kTooShort: return "datagram shorter than the 8-byte radio header";
    case FrameError::kBadMagic: return "bad magic (not a commap radio frame)";
    case FrameError::kBadVersion: return "unsupported radio frame version";
    case FrameError::kBadReserved: return "reserved header byte is not 0";
    case FrameError::kLengthMismatch: return "payload length field does not match the datagram";
    case FrameError::kTooLarge: return "payload larger than the radio maximum";
  }
  return "unknown error";
}

std::size_t encode_radio_frame(int sender_id, std::span<const std::uint8_t> payload,
                               std::span<std::uint8_t> out) {
  if (payload.size() > kMaxRadioPayload || sender_id < 0 || sender_id > 0xffff ||
      out.size() < kRadioHeaderBytes + payload.size())
    return 0;
  out[0] = 'C';
  out[1] = 'R';
  out[2] = kRadioVersion;
  out[3] = 0;
  le::put_u16(out.data() + 4, static_cast<std::uint16_t>(sender_id));
  le::put_u16(out.data() + 6, static_cast<std::uint16_t>(payload.size()));
  if (!payload.empty()) std::memcpy(out.data() + kRadioHeaderBytes, payload.data(), payload.size());
  return kRadioHeaderBytes + payload.size();
}

DecodedFrame decode_radio_frame(std::span<const std::uint8_t> d) {
  DecodedFrame f;
  if (d.size() < kRadioHeaderBytes) {
    f.error = FrameError::kTooShort;
    return f;
  }
  if (d[0] != 'C' || d[1] != 'R') {
    f.error = FrameError::kBadMagic;
    return f;
  }
  if (d[2] != kRadioVersion) {
    f.error = FrameError::kBadVersion;
    return f;
  }
  if (d[3] != 0) {
    f.error = FrameError::kBadReserved;
    return f;
  }
  const std::size_t len = le::get_u16(d.data() + 6);
  if (len > kMaxRadioPayload) {
    f.error = FrameError::kTooLarge;
    return f;
  }
  if (len != d.size() - kRadioHeaderBytes) {
    f.error = FrameError::kLengthMismatch;
    return f;
  }
  f.sender_id = le::get_u16(d.data() + 4);
  f.payload = d.subspan(kRadioHeaderBytes, len);
  return f;
}

}  // namespace commap::hal
