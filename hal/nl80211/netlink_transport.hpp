// What the station reader needs from a netlink socket: send one request, receive one datagram
// with a time budget. The real one is hal/linux/nl80211_socket.hpp; tests use canned replies
// (hal/fake/canned_netlink.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/clock.hpp"

namespace commap::hal::nl {

struct RecvResult {
  enum class Status { kData, kTimeout, kTruncated, kError };
  Status status = Status::kTimeout;
  std::size_t size = 0;  // bytes in the buffer (kData; kTruncated: the part that fitted)
  int error = 0;         // errno for kError
};

class NetlinkTransport {
 public:
  virtual ~NetlinkTransport() = default;
  // Sends one request; 0 on success, else an errno.
  virtual int send(std::span<const std::uint8_t> request) = 0;
  // Waits at most `timeout` for one datagram and copies it into buf.
  virtual RecvResult recv(std::span<std::uint8_t> buf, Nanos timeout) = 0;
};

// Sees every chunk the reader receives (for --capture); must not allocate if the caller
// needs the poll to be allocation-free.
class ChunkObserver {
 public:
  virtual ~ChunkObserver() = default;
  virtual void on_chunk(std::span<const std::uint8_t> chunk) = 0;
};

}  // namespace commap::hal::nl
