// Capture replay through the station parser.
#include "hal/nl80211/replay.hpp"

#include <linux/genetlink.h>

#include <cstring>
#include <vector>

#include "hal/nl80211/capture_file.hpp"
#include "hal/nl80211/netlink_bytes.hpp"

namespace commap::hal::nl {

std::string describe_report(const ProblemReport& r) {
  std::string s = describe(r.problem);
  switch (r.problem) {
    case Problem::kTruncatedHeader:
    case Problem::kTruncatedPayload:
      s += " (" + std::to_string(r.claimed) + " bytes, need " + std::to_string(r.available) + ")";
      break;
    case Problem::kTruncatedMessage:
    case Problem::kBadMessageLength:
    case Problem::kBadAttributeLength:
      s += " (length " + std::to_string(r.claimed) + ", " + std::to_string(r.available) +
           " bytes remain)";
      break;
    case Problem::kBadAttributeSize:
      s += " (size " + std::to_string(r.claimed) + ", expected " + std::to_string(r.available) +
           ")";
      break;
    default:
      break;
  }
  return s;
}

ReplayResult replay_capture(std::span<const std::uint8_t> file, StationSink& sink) {
  ReplayResult res;
  CaptureReader reader(file);
  StationDumpParser parser;
  // A station message is at least 32 bytes (16 header, 4 genl header, 12 MAC attribute), so
  // chunk.size() / 32 + 1 entries hold every station one record can carry. Grown per record
  // rather than sized for the largest record up front: most captures have small records.
  std::vector<StationInfo> out;
  std::span<const std::uint8_t> chunk;
  std::size_t offset = 0;
  bool in_reply = false;
  auto fail = [&](std::size_t at, const std::string& what) {
    res.ok = false;
    res.error = "offset " + std::to_string(at) + ": " + what;
    res.counters = parser.counters();
    res.family = parser.family();
    return res;
  };
  for (;;) {
    const CaptureReader::Status st = reader.next(chunk, offset);
    if (st == CaptureReader::Status::kEnd) break;
    if (st == CaptureReader::Status::kError) {
      res.ok = false;
      res.error = reader.error();
      res.counters = parser.counters();
      return res;
    }
    ++res.chunks;
    if (chunk.size() >= kNlMsgHdrLen && load<std::uint16_t>(chunk.data() + 4) == GENL_ID_CTRL) {
      const FamilyReply fr = parse_family_reply(chunk);
      if (fr.status == FamilyReply::Status::kFound) {
        parser.begin(fr.family_id, std::nullopt);
        continue;
      }
      if (fr.status == FamilyReply::Status::kKernelError) {
        ++res.kernel_errors;
        sink.on_kernel_error(offset, fr.error);
        continue;
      }
      if (fr.status == FamilyReply::Status::kNoFamilyId)
        return fail(offset, "family reply without CTRL_ATTR_FAMILY_ID");
      if (fr.status == FamilyReply::Status::kMalformed)
        return fail(offset + fr.report.offset, describe_report(fr.report));
      continue;
    }
    if (!in_reply) {
      parser.begin(parser.family(), std::nullopt);
      in_reply = true;
    }
    if (out.size() < chunk.size() / 32 + 1) out.resize(chunk.size() / 32 + 1);
    std::size_t n = 0;
    const FeedResult f = parser.feed(chunk, out, n);
    for (std::size_t i = 0; i < n; ++i) sink.on_station(out[i]);
    switch (f.state) {
      case DumpState::kMore: break;
      case DumpState::kDone:
        ++res.replies;
        in_reply = false;
        break;
      case DumpState::kKernelError:
        ++res.kernel_errors;
        sink.on_kernel_error(offset, f.error);
        in_reply = false;
        break;
      case DumpState::kMalformed:
        return fail(offset + f.report.offset, describe_report(f.report));
    }
  }
  res.counters = parser.counters();
  res.family = parser.family();
  return res;
}

}  // namespace commap::hal::nl
