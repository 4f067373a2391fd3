// The real netlink transport: an AF_NETLINK / NETLINK_GENERIC socket, non-blocking, with poll()
// for the time budget and MSG_TRUNC to notice datagrams larger than the buffer. Plus the
// start-up that turns an interface name into a ready station reader, with errors a person can
// act on ("no such interface", "nl80211 not available", "not a wireless interface").
#pragma once

#include <memory>
#include <string>

#include "common/result.hpp"
#include "hal/clock.hpp"
#include "hal/nl80211/netlink_transport.hpp"
#include "hal/nl80211/peer_table.hpp"
#include "hal/nl80211/station_reader.hpp"

namespace commap::hal {

class NetlinkSocket final : public nl::NetlinkTransport {
 public:
  NetlinkSocket() = default;
  ~NetlinkSocket() override;
  NetlinkSocket(const NetlinkSocket&) = delete;
  NetlinkSocket& operator=(const NetlinkSocket&) = delete;

  // Opens and binds the socket; 0 or an errno.
  int open();
  int send(std::span<const std::uint8_t> request) override;
  nl::RecvResult recv(std::span<std::uint8_t> buf, Nanos timeout) override;

 private:
  int fd_ = -1;
};

// Everything a live reader needs, built once at start (this allocates; polls do not).
struct Nl80211Reader {
  NetlinkSocket socket;
  std::unique_ptr<nl::StationReader> reader;
  std::uint16_t family = 0;
  unsigned ifindex = 0;
};

// Opens the reader for interface `iface`, checks that the interface exists, resolves nl80211
// and makes one station dump to prove the interface is wireless; or an Error naming the
// interface and what is wrong. The observer (may be nullptr) sees the family reply as well as
// every later chunk.
Result<std::unique_ptr<Nl80211Reader>> open_nl80211_reader(const std::string& iface, const Clock& clock,
                                                           const PeerTable& peers,
                                                           nl::ChunkObserver* observer = nullptr);

}  // namespace commap::hal
