// libFuzzer target: the Kobuki frame finder and the feedback and command decoders on arbitrary
// bytes in arbitrary chunks. The first two input bytes seed the chunk sizes; the rest is the
// stream. Checks: every frame found is well formed, every byte is accounted for, the frames do
// not depend on the chunking (the whole stream fed at once finds the same ones), and decoding
// and JSON formatting of whatever was found stay within their buffers.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "hal/kobuki/commands.hpp"
#include "hal/kobuki/feedback.hpp"
#include "tools/lib/feedback_json.hpp"
#include "hal/kobuki/frame_finder.hpp"

using namespace commap::hal::kobuki;
using commap::tools::format_feedback_json;

namespace {

struct Digest {
  std::uint64_t frames = 0, bytes = 0, hash = 1469598103934665603ull;
  void add(std::span<const std::uint8_t> p) {
    ++frames;
    bytes += p.size() + kFrameOverhead;
    for (std::uint8_t b : p) hash = (hash ^ b) * 1099511628211ull;
    hash = (hash ^ 0x100) * 1099511628211ull;
  }
};

void check_payload(std::span<const std::uint8_t> p, std::uint64_t frame) {
  if (p.size() < 2 || p.size() > kMaxPayload || !payload_tiles(p)) std::abort();
  Feedback fb;
  const PayloadCounts c = decode_payload(p, fb);
  if (c.truncated) std::abort();
  char line[512];
  SubPayloadReader r(p);
  SubPayload s;
  std::uint32_t n = 0;
  while (r.next(s)) {
    ++n;
    Feedback one;
    if (decode_feedback(s, one) == DecodeStatus::kOk) {
      if (one.gyro.samples > kMaxGyroSamples) std::abort();
      if (format_feedback_json(s.id, one, frame, line) == 0) std::abort();
    }
    Command cmd;
    (void)decode_command(s, cmd);
  }
  if (n != c.ok + c.malformed + c.unknown) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  std::uint32_t rng = (static_cast<std::uint32_t>(data[0]) << 8 | data[1]) * 2654435761u + 1;
  const std::span<const std::uint8_t> stream(data + 2, size - 2);

  FrameFinder chunked;
  Digest a;
  auto on_a = [&](std::span<const std::uint8_t> p) {
    check_payload(p, a.frames);
    a.add(p);
  };
  std::size_t pos = 0;
  while (pos < stream.size()) {
    rng ^= rng << 13; rng ^= rng >> 17; rng ^= rng << 5;
    const std::size_t n = std::min<std::size_t>(stream.size() - pos, 1 + rng % 300);
    chunked.push(stream.subspan(pos, n), on_a);
    pos += n;
  }
  chunked.finish(on_a);

  FrameFinder whole;
  Digest b;
  whole.push(stream, [&](std::span<const std::uint8_t> p) { b.add(p); });
  whole.finish([&](std::span<const std::uint8_t> p) { b.add(p); });

  const FinderCounters& c = chunked.counters();
  if (c.bytes_in != stream.size() || chunked.buffered() != 0) std::abort();
  if (a.bytes + c.skipped_bytes != stream.size()) std::abort();
  if (c.frames_ok != a.frames) std::abort();
  if (a.frames != b.frames || a.hash != b.hash || c.skipped_bytes != whole.counters().skipped_bytes ||
      c.checksum_errors != whole.counters().checksum_errors) {
    std::abort();
  }
  return 0;
}
