// The shared UDP receive side (see datagram_socket.hpp): socket set-up and one recvmsg.
#include "hal/linux/datagram_socket.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace commap::hal {

Result<DatagramSocket> DatagramSocket::open(const char* who) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{std::string(who) + ": socket: " + std::strerror(errno)};
  DatagramSocket s(fd, who);
  // Each datagram then comes with the kernel's count of those it dropped for a full queue.
  const int one = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0)
    return Error{std::string(who) + ": SO_RXQ_OVFL: " + std::strerror(errno)};
  return s;
}

DatagramSocket::DatagramSocket(DatagramSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), who_(other.who_), bound_port_(other.bound_port_) {}

DatagramSocket& DatagramSocket::operator=(DatagramSocket&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    who_ = other.who_;
    bound_port_ = other.bound_port_;
  }
  return *this;
}

DatagramSocket::~DatagramSocket() {
  if (fd_ >= 0) ::close(fd_);
}

Status DatagramSocket::bind(in_addr address, std::uint16_t port) {
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr = address;
  local.sin_port = htons(port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    const int err = errno;
    char text[INET_ADDRSTRLEN] = "?";
    (void)::inet_ntop(AF_INET, &address, text, sizeof text);
    return Error{std::string(who_) + ": bind " + text + ":" + std::to_string(port) + ": " + std::strerror(err)};
  }
  socklen_t len = sizeof local;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len) == 0) bound_port_ = ntohs(local.sin_port);
  return Done{};
}

DatagramSocket::Read DatagramSocket::read_one(std::span<std::uint8_t> buffer, const DatagramCounts& counts,
                                              std::size_t& size) {
  iovec iov{buffer.data(), buffer.size()};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control_.data();
  msg.msg_controllen = control_.size();
  // MSG_TRUNC: the datagram's whole length even when the buffer took less, so a longer one is
  // seen as such, not read as a cut-off shorter one.
  const ssize_t k = ::recvmsg(fd_, &msg, MSG_DONTWAIT | MSG_TRUNC);
  if (k < 0) {
    if (errno == EINTR) return Read::kSkipped;
    if (errno != EAGAIN && errno != EWOULDBLOCK) ++counts.errors;
    return Read::kNone;
  }
  // The kernel's count of datagrams it dropped for a full receive queue (cumulative, 32 bits):
  // a sender faster than the loop reads loses datagrams the owner never sees.
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
      std::uint32_t dropped = 0;
      std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
      counts.queue_full = dropped;
    }
  }
  if (static_cast<std::size_t>(k) > buffer.size()) {
    ++counts.oversize;
    return Read::kSkipped;
  }
  size = static_cast<std::size_t>(k);
  return Read::kDatagram;
}

}  // namespace commap::hal
