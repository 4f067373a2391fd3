// Capture file framing: magic, then u32-length-prefixed recv() chunks.
#include "hal/nl80211/capture_file.hpp"

#include <cstring>

#include "common/le_bytes.hpp"

namespace commap::hal::nl {
using le::get_u32;
using le::put_u32;

CaptureWriter::CaptureWriter(std::FILE* f) : f_(f) {
  ok_ = std::fwrite(kCaptureMagic, 1, sizeof kCaptureMagic, f_) == sizeof kCaptureMagic;
}

void CaptureWriter::on_chunk(std::span<const std::uint8_t> chunk) {
  if (chunk.empty() || chunk.size() > kMaxCaptureRecord) return;
  std::uint8_t len[4];
  put_u32(len, static_cast<std::uint32_t>(chunk.size()));
  ok_ = ok_ && std::fwrite(len, 1, 4, f_) == 4 &&
        std::fwrite(chunk.data(), 1, chunk.size(), f_) == chunk.size() && std::fflush(f_) == 0;
  ++records_;
}

std::string capture_header() { return std::string(kCaptureMagic, sizeof kCaptureMagic); }

void append_capture_record(std::string& out, std::span<const std::uint8_t> chunk) {
  std::uint8_t len[4];
  put_u32(len, static_cast<std::uint32_t>(chunk.size()));
  out.append(reinterpret_cast<const char*>(len), 4);
  out.append(reinterpret_cast<const char*>(chunk.data()), chunk.size());
}

CaptureReader::Status CaptureReader::next(std::span<const std::uint8_t>& chunk,
                                          std::size_t& offset) {
  if (!error_.empty()) return Status::kError;
  if (!header_done_) {
    if (file_.size() < sizeof kCaptureMagic ||
        std::memcmp(file_.data(), kCaptureMagic, sizeof kCaptureMagic) != 0) {
      error_ = "offset 0: not a commap-rssi capture (the file must start with \"CMNLCAP1\")";
      return Status::kError;
    }
    pos_ = sizeof kCaptureMagic;
    header_done_ = true;
  }
  if (pos_ == file_.size()) return Status::kEnd;
  const std::size_t remaining = file_.size() - pos_;
  if (remaining < 4) {
    error_ = "offset " + std::to_string(pos_) + ": record length cut off (" +
             std::to_string(remaining) + " of 4 bytes)";
    return Status::kError;
  }
  const std::uint32_t len = get_u32(file_.data() + pos_);
  if (len == 0 || len > kMaxCaptureRecord) {
    error_ = "offset " + std::to_string(pos_) + ": record length " + std::to_string(len) +
             " out of range (1.." + std::to_string(kMaxCaptureRecord) + ")";
    return Status::kError;
  }
  if (len > remaining - 4) {
    error_ = "offset " + std::to_string(pos_) + ": record of " + std::to_string(len) +
             " bytes but only " + std::to_string(remaining - 4) + " remain";
    return Status::kError;
  }
  offset = pos_ + 4;
  chunk = file_.subspan(offset, len);
  pos_ = offset + len;
  return Status::kRecord;
}

}  // namespace commap::hal::nl
