// UDP pose source: non-blocking socket drained into the external pose source.
#include "hal/pose/udp_pose_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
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
    const ssize_t k = ::recv(fd_, buf_.data(), buf_.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (k < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) ++socket_errors_;
      break;
    }
    if (static_cast<std::size_t>(k) > kPoseDatagramBytes) {
      ++oversize_;
      continue;
    }
    (void)source_.on_datagram({buf_.data(), static_cast<std::size_t>(k)}, clock_.now());
  }
  return source_.pose(now);
}

}  // namespace commap::hal
