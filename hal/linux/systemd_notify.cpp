// SystemdNotifier: sd_notify's datagrams over $NOTIFY_SOCKET (hal/linux/systemd_notify.hpp).
#include "hal/linux/systemd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstddef>
#include <cstring>

namespace commap::hal {

SystemdNotifier::SystemdNotifier() {
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (path == nullptr || path[0] == '\0') return;
  const std::size_t len = std::strlen(path);
  sockaddr_un addr{};
  if ((path[0] != '/' && path[0] != '@') || len >= sizeof addr.sun_path) return;
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path, len);
  if (path[0] == '@') addr.sun_path[0] = '\0';  // abstract namespace
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) return;
  // Connected once, so every later message is one send() with no address to build.
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr),
                static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + len)) != 0) {
    ::close(fd_);
    fd_ = -1;
    return;
  }
  const char* usec = std::getenv("WATCHDOG_USEC");
  const char* pid = std::getenv("WATCHDOG_PID");
  const bool for_us = pid == nullptr || std::strtoll(pid, nullptr, 10) == static_cast<long long>(::getpid());
  if (usec != nullptr && for_us) {
    char* end = nullptr;
    const long long us = std::strtoll(usec, &end, 10);
    if (end != usec && *end == '\0' && us > 0) watchdog_ = static_cast<Nanos>(us) * 1000;
  }
}

SystemdNotifier::~SystemdNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

void SystemdNotifier::keepalive(Nanos now) {
  if (fd_ < 0 || watchdog_ <= 0) return;
  // A quarter of the period: two pings may be lost or late before systemd gives up on us.
  if (last_ping_ >= 0 && now - last_ping_ < watchdog_ / 4) return;
  last_ping_ = now;
  send("WATCHDOG=1");
}

void SystemdNotifier::send(const char* text) {
  if (fd_ < 0) return;
  if (::send(fd_, text, std::strlen(text), MSG_NOSIGNAL) >= 0) {
    ++sent_;
  } else {
    ++failed_;
  }
}

}  // namespace commap::hal
