// One-line JSON for decoded Kobuki feedback sub-payloads and for the stream counters, as
// kobuki-dump prints them: "id" and the reference's field names in snake_case, raw values.
// Writes into a caller's buffer; no allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/kobuki/feedback.hpp"
#include "hal/kobuki/frame_finder.hpp"

namespace commap::tools {

using hal::kobuki::Feedback;
using hal::kobuki::FinderCounters;

// Formats sub-payload `id` of fb (which must be present in fb) as a JSON object without a
// newline; frame is the frame's sequence number in the stream. Returns the length, or 0 when
// the id is not a feedback id or the buffer is too small (512 bytes always suffice).
std::size_t format_feedback_json(std::uint8_t id, const Feedback& fb, std::uint64_t frame, std::span<char> out);

struct DumpCounters {
  std::uint64_t subpayloads = 0, malformed_subpayloads = 0, unknown_subpayloads = 0;
};
// The summary line: {"summary":true, bytes, frames, checksum_errors, ...}.
std::size_t format_summary_json(const FinderCounters& f, const DumpCounters& d, std::span<char> out);

}  // namespace commap::tools
