// UDP radio: socket set-up per destination kind, non-blocking send and receive.
#include "hal/linux/udp_radio.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace commap::hal {
namespace {

bool parse_ipv4(const std::string& s, in_addr& out) { return ::inet_pton(AF_INET, s.c_str(), &out) == 1; }

bool is_multicast(const in_addr& a) { return (ntohl(a.s_addr) >> 28) == 0xe; }

std::string sys_error(const std::string& what) { return what + ": " + std::strerror(errno); }

}  // namespace

Result<std::unique_ptr<UdpRadio>> UdpRadio::open(const UdpRadioConfig& c, const Clock& clock) {
  if (c.self_id < 0 || c.self_id > 0xffff) {
    return Error{"radio: robot id " + std::to_string(c.self_id) + " does not fit the 16-bit header field"};
  }
  in_addr bind_addr{};
  in_addr dest_addr{};
  if (!parse_ipv4(c.bind_address, bind_addr)) {
    return Error{"radio: bind address '" + c.bind_address + "' is not a numeric IPv4 address"};
  }
  if (!parse_ipv4(c.destination, dest_addr)) {
    return Error{"radio: destination '" + c.destination + "' is not a numeric IPv4 address"};
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return Error{sys_error("radio: socket")};
  }
  std::unique_ptr<UdpRadio> r(new UdpRadio(fd, c.self_id, clock));
  const int one = 1;
  // Every robot process on a machine (the simulator's tests, or a restart) shares the port.
  if (::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) {
    return Error{sys_error("radio: SO_REUSEADDR")};
  }
  if (::setsockopt(fd, SOL_SOCKET, SO_BROADCAST, &one, sizeof one) != 0) {
    return Error{sys_error("radio: SO_BROADCAST")};
  }
  (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &c.receive_buffer_bytes, sizeof c.receive_buffer_bytes);
  // The kernel then tells, with each datagram, how many it dropped for a full receive queue.
  (void)::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  if (!c.device.empty() &&
      ::setsockopt(fd, SOL_SOCKET, SO_BINDTODEVICE, c.device.c_str(),
                   static_cast<socklen_t>(c.device.size())) != 0) {
    return Error{sys_error("radio: SO_BINDTODEVICE " + c.device)};
  }
  if (is_multicast(dest_addr)) {
    in_addr ifaddr{};
    if (!parse_ipv4(c.multicast_interface, ifaddr)) {
      return Error{"radio: multicast destination " + c.destination +
              " needs multicast_interface, the local IPv4 address of the interface"};
    }
    ip_mreq mreq{};
    mreq.imr_multiaddr = dest_addr;
    mreq.imr_interface = ifaddr;
    const unsigned char ttl = 1;  // the team is one hop
    const unsigned char loop = 1; // several robots may share a host (tests, simulator)
    if (::setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0 ||
        ::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &ifaddr, sizeof ifaddr) != 0 ||
        ::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) != 0 ||
        ::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) != 0) {
      return Error{sys_error("radio: joining multicast group " + c.destination + " on " +
                        c.multicast_interface)};
    }
  }
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr = bind_addr;
  local.sin_port = htons(c.port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    return Error{sys_error("radio: bind " + c.bind_address + ":" + std::to_string(c.port))};
  }
  socklen_t len = sizeof local;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) == 0)
    r->bound_port_ = ntohs(local.sin_port);
  r->dest_.sin_family = AF_INET;
  r->dest_.sin_addr = dest_addr;
  r->dest_.sin_port = htons(c.destination_port);
  return r;
}

UdpRadio::~UdpRadio() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpRadio::set_destination(const std::string& address, std::uint16_t port) {
  in_addr a{};
  if (!parse_ipv4(address, a)) return false;
  dest_.sin_addr = a;
  dest_.sin_port = htons(port);
  return true;
}

SendResult UdpRadio::send(std::span<const std::uint8_t> payload) {
  if (payload.size() > kMaxRadioPayload) {
    ++counters_.too_large;
    return SendResult::kTooLarge;
  }
  const std::size_t n = encode_radio_frame(self_id_, payload, tx_);
  for (;;) {
    const ssize_t k = ::sendto(fd_, tx_.data(), n, MSG_DONTWAIT,
                               reinterpret_cast<const sockaddr*>(&dest_), sizeof dest_);
    if (k == static_cast<ssize_t>(n)) {
      ++counters_.sent;
      return SendResult::kSent;
    }
    if (k < 0 && errno == EINTR) continue;
    if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
      ++counters_.would_block;
      return SendResult::kWouldBlock;
    }
    ++counters_.errors;
    return SendResult::kError;
  }
}

bool UdpRadio::receive(ReceivedDatagram& out) {
  for (int i = 0; i < kMaxReadsPerReceive; ++i) {
    iovec iov{rx_.data(), rx_.size()};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control_.data();
    msg.msg_controllen = control_.size();
    const ssize_t k = ::recvmsg(fd_, &msg, MSG_DONTWAIT | MSG_TRUNC);
    if (k < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) ++counters_.errors;
      return false;
    }
    // The socket's drop count so far (cumulative, 32 bits): the receive queue was full.
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        counters_.queue_full = dropped;
      }
    }
    if (static_cast<std::size_t>(k) > kMaxRadioFrame) {
      ++counters_.truncated;
      continue;
    }
    const DecodedFrame f = decode_radio_frame({rx_.data(), static_cast<std::size_t>(k)});
    if (f.error != FrameError::kNone) {
      ++counters_.malformed;
      continue;
    }
    if (f.sender_id == self_id_) {
      ++counters_.own;
      continue;
    }
    out.sender_id = f.sender_id;
    out.signal_dbm.reset();  // UDP does not know; the RSSI source does
    out.stamp = clock_.now();
    out.size = f.payload.size();
    if (!f.payload.empty()) std::memcpy(out.data.data(), f.payload.data(), f.payload.size());
    ++counters_.received;
    return true;
  }
  return false;
}

}  // namespace commap::hal
