// UDP pose source: non-blocking socket drained into the external pose source.
#include "hal/pose/udp_pose_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace commap::hal {

Result<std::unique_ptr<UdpPoseSource>> UdpPoseSource::open(const UdpPoseConfig& c, const Clock& clock) {
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = htons(c.port);
  if (::inet_pton(AF_INET, c.bind_address.c_str(), &local.sin_addr) != 1) {
    return Error{"pose: bind address '" + c.bind_address + "' is not a numeric IPv4 address"};
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return Error{std::string("pose: socket: ") + std::strerror(errno)};
  }
  std::unique_ptr<UdpPoseSource> s(new UdpPoseSource(fd, c, clock));
  // Each datagram then comes with the kernel's count of those it dropped for a full queue.
  const int one = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0)
    return Error{std::string("pose: SO_RXQ_OVFL: ") + std::strerror(errno)};
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    return Error{"pose: bind " + c.bind_address + ":" + std::to_string(c.port) + ": " +
            std::strerror(errno)};
  }
  socklen_t len = sizeof local;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) == 0)
    s->bound_port_ = ntohs(local.sin_port);
  return s;
}

UdpPoseSource::~UdpPoseSource() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<PoseEstimate> UdpPoseSource::pose(Nanos now) {
  for (int i = 0; i < kMaxReadsPerPoll; ++i) {
    iovec iov{buf_.data(), buf_.size()};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control_.data();
    msg.msg_controllen = control_.size();
    const ssize_t k = ::recvmsg(fd_, &msg, MSG_DONTWAIT | MSG_TRUNC);
    if (k < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) ++socket_errors_;
      break;
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        std::uint32_t dropped = 0;  // cumulative, 32 bits
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        queue_full_ = dropped;
      }
    }
    if (static_cast<std::size_t>(k) > kPoseDatagramBytes) {
      ++oversize_;
      continue;
    }
    (void)source_.on_datagram({buf_.data(), static_cast<std::size_t>(k)}, clock_.now());
  }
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
