// Kobuki framing helpers (see frame.hpp).
#include "hal/kobuki/frame.hpp"

#include <cstring>

namespace commap::hal::kobuki {

std::uint8_t checksum(std::uint8_t len, std::span<const std::uint8_t> payload) {
  std::uint8_t cs = len;
  for (std::uint8_t b : payload) cs = static_cast<std::uint8_t>(cs ^ b);
  return cs;
}

std::size_t write_frame(std::span<const std::uint8_t> payload, std::span<std::uint8_t> out) {
  if (payload.size() > kMaxPayload || out.size() < payload.size() + kFrameOverhead) return 0;
  const auto len = static_cast<std::uint8_t>(payload.size());
  out[0] = kHeader0;
  out[1] = kHeader1;
  out[2] = len;
  if (!payload.empty()) std::memmove(out.data() + 3, payload.data(), payload.size());
  out[3 + payload.size()] = checksum(len, payload);
  return payload.size() + kFrameOverhead;
}

bool SubPayloadReader::next(SubPayload& out) {
  if (pos_ >= payload_.size()) return false;
  if (payload_.size() - pos_ < 2) { truncated_ = true; pos_ = payload_.size(); return false; }
  const std::uint8_t id = payload_[pos_];
  const std::size_t slen = payload_[pos_ + 1];
  if (payload_.size() - pos_ - 2 < slen) { truncated_ = true; pos_ = payload_.size(); return false; }
  out.id = id;
  out.body = payload_.subspan(pos_ + 2, slen);
  pos_ += 2 + slen;
  return true;
}

bool payload_tiles(std::span<const std::uint8_t> payload) {
  if (payload.empty()) return false;
  SubPayloadReader r(payload);
  SubPayload s;
  while (r.next(s)) {
  }
  return r.ok();
}

}  // namespace commap::hal::kobuki
