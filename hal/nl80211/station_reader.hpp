// The nl80211 RSSI source: sends GET_STATION (dump, or one MAC) over a netlink transport,
// collects the reply over as many recv() calls as it takes within a time budget, and reports
// each peer's signal with its age and robot id. All buffers are members, sized at construction:
// a poll never allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "hal/clock.hpp"
#include "hal/nl80211/netlink_transport.hpp"
#include "hal/nl80211/peer_table.hpp"
#include "hal/nl80211/station_parser.hpp"
#include "hal/rssi_source.hpp"

namespace commap::hal::nl {

// One recv() of a dump fits in 8 KiB; 32 KiB is what libmnl sizes dump buffers at.
inline constexpr std::size_t kRecvBufferBytes = 32 * 1024;

struct StationReaderConfig {
  std::uint32_t ifindex = 0;
  std::uint16_t family = 0;               // resolved nl80211 family id
  Nanos budget = 200 * kNanosPerMilli;    // longest a poll or query may wait for its reply
};

enum class ReaderError {
  kNone,
  kSend,        // send() failed (errno in last_errno)
  kTimeout,     // the reply did not complete within the budget
  kRecv,        // recv() failed (errno in last_errno)
  kTruncated,   // a datagram did not fit the receive buffer
  kKernel,      // NLMSG_ERROR (errno in last_errno: ENODEV, EOPNOTSUPP, ENOENT...)
  kMalformed,   // the reply did not parse (details in the parser's counters)
};
const char* describe(ReaderError e);

struct ReaderCounters {
  std::uint64_t polls = 0;
  std::uint64_t queries = 0;
  std::uint64_t failures = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t kernel_errors = 0;
  std::uint64_t recv_errors = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t truncated_datagrams = 0;
  std::uint64_t malformed = 0;
};

class StationReader final : public RssiSource {
 public:
  StationReader(NetlinkTransport& transport, const Clock& clock, const PeerTable& peers,
                const StationReaderConfig& config);

  // Every station of the dump, with or without a usable signal; std::nullopt on failure.
  std::optional<std::size_t> poll_stations(std::span<StationInfo> out);
  // One station; std::nullopt when it is unknown to the kernel (ENOENT) or on failure.
  std::optional<StationInfo> query_station(const MacAddress& mac);

  // RssiSource: stations with a usable signal only, mapped to robot ids.
  std::optional<std::size_t> poll(std::span<RssiReading> out) override;
  std::optional<RssiReading> query(const MacAddress& mac) override;
  RssiSourceDrops drops() const override;

  // Every received chunk goes to the observer as well (nullptr: none).
  void set_observer(ChunkObserver* observer) { observer_ = observer; }

  const NetlinkCounters& parse_counters() const { return parser_.counters(); }
  const ReaderCounters& counters() const { return counters_; }
  ReaderError last_error() const { return last_error_; }
  int last_errno() const { return last_errno_; }
  const ProblemReport& last_problem() const { return last_problem_; }

 private:
  // Sends the request in request_ and parses the reply into out.
  std::optional<std::size_t> exchange(std::size_t request_len, std::uint32_t seq,
                                      std::span<StationInfo> out);
  std::optional<std::size_t> fail(ReaderError e, int err = 0);
  RssiReading to_reading(const StationInfo& s, Nanos now) const;

  NetlinkTransport& transport_;
  const Clock& clock_;
  const PeerTable& peers_;
  StationReaderConfig config_;
  ChunkObserver* observer_ = nullptr;
  StationDumpParser parser_;
  ReaderCounters counters_;
  ReaderError last_error_ = ReaderError::kNone;
  int last_errno_ = 0;
  ProblemReport last_problem_;
  std::uint32_t seq_ = 1;
  std::array<std::uint8_t, 64> request_{};
  std::array<std::uint8_t, kRecvBufferBytes> recv_buf_{};
  std::array<StationInfo, kMaxPeers> scratch_{};
};

// Resolves the nl80211 family id (CTRL_CMD_GETFAMILY) within the budget. On failure returns
// the reply as parsed (kKernelError with ENOENT: the kernel has no nl80211), or kMalformed with
// error = ETIMEDOUT or the send/recv errno.
FamilyReply resolve_nl80211_family(NetlinkTransport& transport, const Clock& clock, Nanos budget,
                                   std::span<std::uint8_t> buf, ChunkObserver* observer = nullptr);

}  // namespace commap::hal::nl
