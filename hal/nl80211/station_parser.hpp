// Parses nl80211 station replies (NL80211_CMD_NEW_STATION messages, NLMSG_DONE, NLMSG_ERROR)
// from the chunks recv() returned, into caller-owned storage. A dump may span several chunks and
// ends with NLMSG_DONE; a one-station reply ends with its single message. Every length is
// bounded by the bytes that remain; everything rejected is counted. Never allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "hal/nl80211/station_info.hpp"

namespace commap::hal::nl {

struct NetlinkCounters {
  std::uint64_t chunks = 0;             // recv() chunks fed
  std::uint64_t messages = 0;           // netlink messages seen (well-formed headers)
  std::uint64_t stations = 0;           // station entries produced
  std::uint64_t dumps_done = 0;         // replies completed (NLMSG_DONE or a single reply)
  std::uint64_t error_replies = 0;      // NLMSG_ERROR with a negative errno
  std::uint64_t acks = 0;               // NLMSG_ERROR with 0
  std::uint64_t truncated = 0;          // message header or body cut off by the chunk's end
  std::uint64_t bad_lengths = 0;        // nlmsg_len or an attribute length out of bounds
  std::uint64_t bad_attributes = 0;     // a known attribute with the wrong payload size
  std::uint64_t missing_mac = 0;        // station message without NL80211_ATTR_MAC
  std::uint64_t unknown_attributes = 0; // attribute ids past this nl80211 version's max: skipped
  std::uint64_t skipped_attributes = 0; // known attributes this parser does not read
  std::uint64_t foreign = 0;            // other families, commands or sequence numbers: skipped
  std::uint64_t no_signal = 0;          // SIGNAL or SIGNAL_AVG of 0 dBm or above
  std::uint64_t overflow = 0;           // stations dropped because the output was full
};

enum class Problem : std::uint8_t {
  kNone,
  kTruncatedHeader,    // fewer than 16 bytes left for a message header
  kTruncatedMessage,   // nlmsg_len larger than the bytes left
  kBadMessageLength,   // nlmsg_len under the header size
  kBadAttributeLength, // attribute length under 4 or past the end of its message or nest
  kBadAttributeSize,   // known attribute with the wrong payload size
  kTruncatedPayload,   // message too short for its fixed header (genlmsghdr, errno)
  kOverrun,            // NLMSG_OVERRUN: the kernel lost part of the reply
};

const char* describe(Problem p);

// Where and why a chunk was rejected.
struct ProblemReport {
  Problem problem = Problem::kNone;
  std::size_t offset = 0;     // byte offset in the chunk
  std::size_t claimed = 0;    // the length (or size) found there
  std::size_t available = 0;  // the bytes that remained (or the size expected)
};

enum class DumpState { kMore, kDone, kKernelError, kMalformed };

struct FeedResult {
  DumpState state = DumpState::kMore;
  int error = 0;  // positive errno for kKernelError
  ProblemReport report;
};

class StationDumpParser {
 public:
  // Starts a new reply. family: the nl80211 family id, or std::nullopt to take the id of the
  // first generic-netlink message found (replays). seq: skip replies with another sequence
  // number (stale answers to an earlier request), or std::nullopt to accept any.
  void begin(std::optional<std::uint16_t> family, std::optional<std::uint32_t> seq);

  // Parses one recv() chunk, appending stations to out[n...]; n is advanced. Stops at the end
  // of the reply (kDone, kKernelError) or at the first malformed message (kMalformed: the rest
  // of the chunk is dropped, since its framing can no longer be trusted).
  FeedResult feed(std::span<const std::uint8_t> chunk, std::span<StationInfo> out,
                  std::size_t& n);

  std::optional<std::uint16_t> family() const { return family_; }
  const NetlinkCounters& counters() const { return counters_; }

 private:
  std::optional<std::uint16_t> family_;
  std::optional<std::uint32_t> seq_;
  NetlinkCounters counters_;
};

// Parses the attributes of one NL80211_CMD_NEW_STATION message (the bytes after the genlmsghdr;
// base_offset is where they start in the chunk). kMalformed comes with a report.
enum class StationParse { kOk, kNoMac, kMalformed };
StationParse parse_station_attributes(std::span<const std::uint8_t> attrs, std::size_t base_offset,
                              StationInfo& out, NetlinkCounters& counters, ProblemReport& report);

// The reply to CTRL_CMD_GETFAMILY for "nl80211".
struct FamilyReply {
  // kNoFamilyId: a family reply without CTRL_ATTR_FAMILY_ID; kNoReply: nothing in the chunk
  // answers the request (other sequence numbers, acks).
  enum class Status { kFound, kKernelError, kMalformed, kNoFamilyId, kNoReply };
  Status status = Status::kMalformed;
  std::uint16_t family_id = 0;
  int error = 0;  // positive errno for kKernelError (ENOENT: no nl80211 in this kernel)
  ProblemReport report;
};
FamilyReply parse_family_reply(std::span<const std::uint8_t> chunk,
                               std::optional<std::uint32_t> seq = std::nullopt);

}  // namespace commap::hal::nl
