// NETLINK_GENERIC socket and the start-up checks of the live nl80211 reader.
#include "hal/linux/nl80211_socket.hpp"

#include <linux/netlink.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

namespace commap::hal {

NetlinkSocket::~NetlinkSocket() {
  if (fd_ >= 0) ::close(fd_);
}

int NetlinkSocket::open() {
  fd_ = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, NETLINK_GENERIC);
  if (fd_ < 0) return errno;
  sockaddr_nl addr{};
  addr.nl_family = AF_NETLINK;  // nl_pid 0: the kernel assigns our port id
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) return errno;
  // Dumps of many stations arrive faster than one poll reads them; give them room.
  const int rcvbuf = 256 * 1024;
  (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  return 0;
}

int NetlinkSocket::send(std::span<const std::uint8_t> request) {
  if (fd_ < 0) return EBADF;
  sockaddr_nl kernel{};
  kernel.nl_family = AF_NETLINK;
  for (;;) {
    const ssize_t n = ::sendto(fd_, request.data(), request.size(), 0,
                               reinterpret_cast<const sockaddr*>(&kernel), sizeof kernel);
    if (n == static_cast<ssize_t>(request.size())) return 0;
    if (n < 0 && errno == EINTR) continue;
    return n < 0 ? errno : EMSGSIZE;
  }
}

nl::RecvResult NetlinkSocket::recv(std::span<std::uint8_t> buf, Nanos timeout) {
  nl::RecvResult r;
  if (fd_ < 0) {
    r.status = nl::RecvResult::Status::kError;
    r.error = EBADF;
    return r;
  }
  pollfd p{fd_, POLLIN, 0};
  // Round up so a budget under 1 ms still waits, not spins.
  const Nanos ms = (timeout + kNanosPerMilli - 1) / kNanosPerMilli;
  const int ready = ::poll(&p, 1, static_cast<int>(ms > 60'000 ? 60'000 : ms));
  if (ready == 0 || (ready < 0 && errno == EINTR)) return r;  // timeout (EINTR: let caller retry)
  if (ready < 0) {
    r.status = nl::RecvResult::Status::kError;
    r.error = errno;
    return r;
  }
  const ssize_t n = ::recv(fd_, buf.data(), buf.size(), MSG_TRUNC | MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return r;
    r.status = nl::RecvResult::Status::kError;
    r.error = errno;
    return r;
  }
  if (static_cast<std::size_t>(n) > buf.size()) {
    r.status = nl::RecvResult::Status::kTruncated;
    r.size = buf.size();
    return r;
  }
  r.status = nl::RecvResult::Status::kData;
  r.size = static_cast<std::size_t>(n);
  return r;
}

Result<std::unique_ptr<Nl80211Reader>> open_nl80211_reader(const std::string& iface, const Clock& clock,
                                                           const PeerTable& peers, nl::ChunkObserver* observer) {
  const unsigned ifindex = ::if_nametoindex(iface.c_str());
  if (ifindex == 0) return Error{"no such interface: " + iface};
  auto out = std::make_unique<Nl80211Reader>();
  out->ifindex = ifindex;
  if (const int err = out->socket.open(); err != 0)
    return Error{std::string("cannot open a generic netlink socket: ") + std::strerror(err)};
  std::array<std::uint8_t, 8192> buf{};
  const Nanos budget = 1000 * kNanosPerMilli;
  const nl::FamilyReply fr = nl::resolve_nl80211_family(out->socket, clock, budget, buf, observer);
  switch (fr.status) {
    case nl::FamilyReply::Status::kFound: break;
    case nl::FamilyReply::Status::kKernelError:
      if (fr.error == ENOENT)
        return Error{"nl80211 not available: this kernel has no nl80211 family (no wireless driver loaded)"};
      return Error{std::string("nl80211 not available: family lookup failed: ") + std::strerror(fr.error)};
    default:
      return Error{std::string("nl80211 not available: bad family lookup reply (") +
                   (fr.error != 0 ? std::strerror(fr.error) : nl::describe(fr.report.problem)) + ")"};
  }
  out->family = fr.family_id;
  nl::StationReaderConfig cfg;
  cfg.ifindex = ifindex;
  cfg.family = fr.family_id;
  out->reader = std::make_unique<nl::StationReader>(out->socket, clock, peers, cfg);
  out->reader->set_observer(observer);
  // One dump now, so that a wired or virtual interface is refused at start, not at every poll.
  std::array<nl::StationInfo, kMaxPeers> probe{};
  if (!out->reader->poll_stations(probe)) {
    const nl::ReaderError e = out->reader->last_error();
    const int err = out->reader->last_errno();
    if (e == nl::ReaderError::kKernel && (err == ENODEV || err == EOPNOTSUPP || err == EINVAL))
      return Error{iface + " is not a wireless interface (nl80211: " + std::strerror(err) + ")"};
    return Error{"nl80211 station dump on " + iface + " failed: " + nl::describe(e) +
                 (err != 0 ? std::string(" (") + std::strerror(err) + ")" : std::string())};
  }
  return out;
}

}  // namespace commap::hal
