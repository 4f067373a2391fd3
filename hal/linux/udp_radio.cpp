// UDP radio: socket set-up per destination kind, non-blocking send and receive.
#include "hal/linux/udp_radio.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/socket.h>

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
  auto socket = DatagramSocket::open("radio");
  if (!socket) return socket.error();
  const int fd = socket.value().fd();
  const int one = 1;
  // Every robot process on a machine (the simulator's tests, or a restart) shares the port.
  if (::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) {
    return Error{sys_error("radio: SO_REUSEADDR")};
  }
  if (::setsockopt(fd, SOL_SOCKET, SO_BROADCAST, &one, sizeof one) != 0) {
    return Error{sys_error("radio: SO_BROADCAST")};
  }
  (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &c.receive_buffer_bytes, sizeof c.receive_buffer_bytes);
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
  if (Status s = socket.value().bind(bind_addr, c.port); !s) return s.error();
  std::unique_ptr<UdpRadio> r(new UdpRadio(std::move(socket.value()), c.self_id, clock));
  r->dest_.sin_family = AF_INET;
  r->dest_.sin_addr = dest_addr;
  r->dest_.sin_port = htons(c.destination_port);
  return r;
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
    const ssize_t k = ::sendto(socket_.fd(), tx_.data(), n, MSG_DONTWAIT,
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
  // Datagrams that are not for us are dropped and counted; the first one that is ends the call.
  return socket_.receive(rx_, kMaxReadsPerReceive, {counters_.queue_full, counters_.truncated, counters_.errors},
                         [&](std::span<const std::uint8_t> datagram) {
                           const DecodedFrame f = decode_radio_frame(datagram);
                           if (f.error != FrameError::kNone) {
                             ++counters_.malformed;
                             return false;
                           }
                           if (f.sender_id == self_id_) {
                             ++counters_.own;
                             return false;
                           }
                           out.sender_id = f.sender_id;
                           out.signal_dbm.reset();  // UDP does not know; the RSSI source does
                           out.stamp = clock_.now();
                           out.size = f.payload.size();
                           if (!f.payload.empty()) std::memcpy(out.data.data(), f.payload.data(), f.payload.size());
                           ++counters_.received;
                           return true;
                         });
}

}  // namespace commap::hal
