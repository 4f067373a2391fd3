// The receive side the robot's three UDP inputs share, written once: the radio
// (hal/linux/udp_radio), the pose datagrams (hal/pose/udp_pose_source) and the simulated signal
// feed (hal/fake/signal_feed). A nonblocking UDP socket that reports the kernel's drops
// (SO_RXQ_OVFL), and a receive loop that reads at most N datagrams into the caller's fixed buffer
// and counts, in the caller's own counters, what the kernel dropped for a full queue, what was
// too long for the buffer and what failed. The control loop calls it: it never allocates.
// Here with the other Linux code; hal/pose/ and hal/fake/ are hal/ too, and the layer order
// (tests/layers/include_order_test.cpp) lets all of hal/ include hal/linux/.
#pragma once

#include <netinet/in.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "common/result.hpp"

namespace commap::hal {

// The owner's counters the receive loop keeps (each owner has its own names for them).
struct DatagramCounts {
  std::uint64_t& queue_full;  // the kernel's drops for a full receive queue: its cumulative count
  std::uint64_t& oversize;    // datagrams longer than the buffer (dropped)
  std::uint64_t& errors;      // recvmsg failures other than "nothing waiting"
};

class DatagramSocket {
 public:
  // A nonblocking, close-on-exec UDP socket with SO_RXQ_OVFL on. `who` starts every Error
  // message ("pose: socket: ...") and must outlive the socket (a string literal).
  static Result<DatagramSocket> open(const char* who);
  DatagramSocket(DatagramSocket&& other) noexcept;
  DatagramSocket& operator=(DatagramSocket&& other) noexcept;
  DatagramSocket(const DatagramSocket&) = delete;
  DatagramSocket& operator=(const DatagramSocket&) = delete;
  ~DatagramSocket();

  // For the owner's further socket options and sends.
  int fd() const { return fd_; }
  // Binds address:port (port 0: any free one; bound_port() then tells which), or an Error
  // "<who>: bind A.B.C.D:PORT: <reason>".
  Status bind(in_addr address, std::uint16_t port);
  std::uint16_t bound_port() const { return bound_port_; }

  // Reads at most `max_reads` waiting datagrams (an interrupted read counts as one, so a call is
  // bounded) into `buffer` and calls on(datagram) for each that fits it; a longer one is counted
  // as oversize and dropped. on returns true to stop early (it took what it wanted). Returns
  // true when on stopped it, false when the reads or the waiting datagrams ran out.
  template <typename OnDatagram>
  bool receive(std::span<std::uint8_t> buffer, int max_reads, const DatagramCounts& counts, OnDatagram&& on) {
    for (int i = 0; i < max_reads; ++i) {
      std::size_t size = 0;
      const Read r = read_one(buffer, counts, size);
      if (r == Read::kNone) return false;
      if (r == Read::kDatagram && on(std::span<const std::uint8_t>(buffer.data(), size))) return true;
    }
    return false;
  }

 private:
  DatagramSocket(int fd, const char* who) : fd_(fd), who_(who) {}
  enum class Read { kDatagram, kSkipped, kNone };  // kSkipped: interrupted, or oversize
  Read read_one(std::span<std::uint8_t> buffer, const DatagramCounts& counts, std::size_t& size);

  int fd_ = -1;
  const char* who_;
  std::uint16_t bound_port_ = 0;
  alignas(8) std::array<std::uint8_t, 64> control_{};  // recvmsg's ancillary data: the drop count
};

}  // namespace commap::hal
