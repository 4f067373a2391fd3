// UDP pose source: non-blocking socket drained into the external pose source.
#include "hal/pose/udp_pose_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>

namespace commap::hal {

Result<std::unique_ptr<UdpPoseSource>> UdpPoseSource::open(const UdpPoseConfig& c, const Clock& clock) {
  in_addr address{};
  if (::inet_pton(AF_INET, c.bind_address.c_str(), &address) != 1) {
    return Error{"pose: bind address '" + c.bind_address + "' is not a numeric IPv4 address"};
  }
  auto socket = DatagramSocket::open("pose");
  if (!socket) return socket.error();
  if (Status s = socket.value().bind(address, c.port); !s) return s.error();
  return std::unique_ptr<UdpPoseSource>(new UdpPoseSource(std::move(socket.value()), c, clock));
}

std::optional<PoseEstimate> UdpPoseSource::pose(Nanos now) {
  (void)socket_.receive(buf_, kMaxReadsPerPoll, {queue_full_, oversize_, socket_errors_},
                        [this](std::span<const std::uint8_t> datagram) {
                          (void)source_.on_datagram(datagram, clock_.now());
                          return false;  // drain them all: the source keeps the newest
                        });
  return source_.pose(now);
}

PoseSourceDrops UdpPoseSource::drops() const {
  const ExternalPoseCounters& c = source_.counters();
  PoseSourceDrops d;
  d.accepted = c.accepted;
  d.queue_full = queue_full_;
  d.oversize = oversize_;
  d.malformed = c.malformed + c.bad_checksum + c.bad_values;
  d.other_robot = c.other_robot;
  d.out_of_order = c.out_of_order;
  d.errors = socket_errors_;
  return d;
}

}  // namespace commap::hal
