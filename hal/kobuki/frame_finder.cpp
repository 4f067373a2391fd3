// The incremental frame finder (see frame_finder.hpp).
#include "hal/kobuki/frame_finder.hpp"

#include <algorithm>
#include <cstring>

namespace commap::hal::kobuki {

void FrameFinder::reset() {
  begin_ = end_ = pending_ = 0;
}

std::size_t FrameFinder::feed(std::span<const std::uint8_t> bytes) {
  if (pending_ != 0) { drop(pending_); pending_ = 0; }
  if (begin_ == end_) begin_ = end_ = 0;
  if (bytes.size() > kCapacity - end_ && begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  const std::size_t n = std::min(bytes.size(), kCapacity - end_);
  if (n > 0) std::memcpy(buf_.data() + end_, bytes.data(), n);
  end_ += n;
  counters_.bytes_in += n;
  return n;
}

bool FrameFinder::next(std::span<const std::uint8_t>& payload, bool at_end) {
  if (pending_ != 0) { drop(pending_); pending_ = 0; }
  for (;;) {
    // Hunt for 0xAA 0x55 (a lone 0xAA at the very end may be the start of one).
    const std::uint8_t* base = buf_.data();
    while (begin_ < end_) {
      const void* hit = std::memchr(base + begin_, kHeader0, end_ - begin_);
      if (hit == nullptr) { skip(end_ - begin_); break; }
      skip(static_cast<std::size_t>(static_cast<const std::uint8_t*>(hit) - (base + begin_)));
      if (end_ - begin_ < 2 || base[begin_ + 1] == kHeader1) break;
      skip(1);
    }
    const std::size_t avail = end_ - begin_;
    if (avail < 3) {
      if (at_end && avail > 0) { ++counters_.truncated_frames; skip(avail); }
      return false;
    }
    const std::uint8_t* f = base + begin_;
    const std::size_t len = f[2];
    if (len < 2) { ++counters_.malformed_frames; skip(1); continue; }
    if (avail < len + kFrameOverhead) {
      if (!at_end) return false;
      ++counters_.truncated_frames;
      skip(1);
      continue;
    }
    std::uint8_t cs = 0;
    for (std::size_t i = 2; i < len + kFrameOverhead; ++i) cs = static_cast<std::uint8_t>(cs ^ f[i]);
    if (cs != 0) { ++counters_.checksum_errors; skip(1); continue; }
    const std::span<const std::uint8_t> body(f + 3, len);
    if (!payload_tiles(body)) { ++counters_.malformed_frames; skip(1); continue; }
    ++counters_.frames_ok;
    pending_ = len + kFrameOverhead;
    payload = body;
    return true;
  }
}

}  // namespace commap::hal::kobuki
