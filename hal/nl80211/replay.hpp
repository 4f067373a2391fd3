// Replays a commap-rssi capture: every recorded chunk goes through the same parser as a live
// poll (family id taken from the recorded family reply, else from the first nl80211 message),
// and each station is handed to a sink. Garbage stops the replay with "offset N: ..." (N is the
// byte offset in the file).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "hal/nl80211/station_parser.hpp"

namespace commap::hal::nl {

class StationSink {
 public:
  virtual ~StationSink() = default;
  virtual void on_station(const StationInfo& s) = 0;
  // A recorded NLMSG_ERROR (not garbage: the kernel refused that request).
  virtual void on_kernel_error(std::size_t /*offset*/, int /*errno_value*/) {}
};

struct ReplayResult {
  bool ok = true;
  std::string error;  // "offset N: what is wrong" when !ok
  std::uint64_t chunks = 0;
  std::uint64_t replies = 0;        // completed dumps and one-station replies
  std::uint64_t kernel_errors = 0;
  std::optional<std::uint16_t> family;
  NetlinkCounters counters;
};

ReplayResult replay_capture(std::span<const std::uint8_t> file, StationSink& sink);

// "attribute length out of bounds (length 300, 40 bytes remain)" and the like.
std::string describe_report(const ProblemReport& r);

}  // namespace commap::hal::nl
