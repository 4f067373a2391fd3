// Incremental Kobuki frame finder: takes a byte stream in chunks of any size, finds frames that
// pass the length and checksum checks and whose sub-payloads tile the payload, and counts what
// it rejects. On any rejection it rescans from the byte after the false header, so a corrupted
// frame (or a header that appears by chance inside data) costs only itself. Fixed buffer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/kobuki/frame.hpp"

namespace commap::hal::kobuki {

struct FinderCounters {
  std::uint64_t bytes_in = 0;          // bytes taken by feed()
  std::uint64_t frames_ok = 0;         // frames returned by next()
  std::uint64_t checksum_errors = 0;   // candidates whose XOR check failed
  std::uint64_t malformed_frames = 0;  // LEN < 2, or sub-payloads not tiling the payload
  std::uint64_t truncated_frames = 0;  // candidates cut off by the end of the stream
  std::uint64_t skipped_bytes = 0;     // bytes that were not part of a returned frame
};

class FrameFinder {
 public:
  // Room for a whole maximal frame behind a false header of maximal LEN, plus slack.
  static constexpr std::size_t kCapacity = 2 * kMaxFrame;

  // Copies as many bytes as fit and returns how many were taken; the rest must be fed again
  // after next() has drained frames. Invalidates the payload last returned by next().
  std::size_t feed(std::span<const std::uint8_t> bytes);
  // Finds the next frame among the buffered bytes. On true, payload views the frame's payload
  // (valid until the next call to feed() or next()). at_end: no more bytes will come, so a
  // candidate that is still incomplete is rejected and the bytes after its header rescanned.
  bool next(std::span<const std::uint8_t>& payload, bool at_end = false);

  // Feeds a whole chunk, calling on_payload(std::span<const uint8_t>) for each frame found.
  template <typename F>
  void push(std::span<const std::uint8_t> bytes, F&& on_payload) {
    std::span<const std::uint8_t> payload;
    while (!bytes.empty()) {
      bytes = bytes.subspan(feed(bytes));
      while (next(payload)) on_payload(payload);
    }
  }
  // At the end of a stream: rejects an incomplete candidate and returns the frames behind it.
  template <typename F>
  void finish(F&& on_payload) {
    std::span<const std::uint8_t> payload;
    while (next(payload, true)) on_payload(payload);
  }

  const FinderCounters& counters() const { return counters_; }
  std::size_t buffered() const { return end_ - begin_; }
  void reset();

 private:
  void drop(std::size_t n) { begin_ += n; }
  void skip(std::size_t n) { begin_ += n; counters_.skipped_bytes += n; }

  std::array<std::uint8_t, kCapacity> buf_{};
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  std::size_t pending_ = 0;  // size of the frame last returned, dropped on the next call
  FinderCounters counters_;
};

}  // namespace commap::hal::kobuki
