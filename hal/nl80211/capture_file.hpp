// The capture file of commap-rssi: the raw datagrams recv() returned from the kernel, in order.
// Format (all integers little-endian):
//   offset 0: 8 bytes magic "CMNLCAP1"
//   then records until the end of the file: u32 length N (1..65536), then N bytes exactly as
//   one recv() returned them (whole netlink messages, host byte order of the capturing machine).
// Writing is for the tool (it allocates nothing per chunk but does file I/O); reading is a pure
// walk over bytes that reports the offset of anything wrong.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

#include "hal/nl80211/netlink_transport.hpp"

namespace commap::hal::nl {

inline constexpr char kCaptureMagic[8] = {'C', 'M', 'N', 'L', 'C', 'A', 'P', '1'};
inline constexpr std::size_t kMaxCaptureRecord = 65536;

// Appends records to an open FILE (the caller owns it). Counts write failures.
class CaptureWriter final : public ChunkObserver {
 public:
  explicit CaptureWriter(std::FILE* f);  // writes the magic
  void on_chunk(std::span<const std::uint8_t> chunk) override;
  bool ok() const { return ok_; }
  std::uint64_t records() const { return records_; }

 private:
  std::FILE* f_;
  bool ok_ = true;
  std::uint64_t records_ = 0;
};

// Appends the framing of one record to `out` (for building captures in memory).
void append_capture_record(std::string& out, std::span<const std::uint8_t> chunk);
std::string capture_header();

class CaptureReader {
 public:
  explicit CaptureReader(std::span<const std::uint8_t> file) : file_(file) {}
  enum class Status { kRecord, kEnd, kError };
  // The next record (chunk, and file offset of its first byte); kError sets error().
  Status next(std::span<const std::uint8_t>& chunk, std::size_t& offset);
  const std::string& error() const { return error_; }  // "offset N: what is wrong"

 private:
  std::span<const std::uint8_t> file_;
  std::size_t pos_ = 0;
  bool header_done_ = false;
  std::string error_;
};

}  // namespace commap::hal::nl
