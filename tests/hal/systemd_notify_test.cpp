// The hand-written sd_notify: READY, STOPPING and the watchdog pings reach the socket systemd
// names in $NOTIFY_SOCKET (a path or an abstract name), paced at a quarter of WATCHDOG_USEC,
// nothing without the variables, a WATCHDOG_PID of another process ignored, and keepalive()
// (loop code) never allocates.
#include <gtest/gtest.h>

#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "hal/linux/systemd_notify.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal {
namespace {

// systemd's end: a datagram socket bound to `name` ("@..." abstract, else a path).
class NotifyServer {
 public:
  explicit NotifyServer(const std::string& name) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, name.data(), name.size());
    if (name[0] == '@') a.sun_path[0] = '\0';
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&a), static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size())) == 0;
  }
  ~NotifyServer() { ::close(fd_); }
  bool bound() const { return bound_; }
  std::vector<std::string> take() {
    std::vector<std::string> out;
    char buf[256];
    for (ssize_t n; (n = ::recv(fd_, buf, sizeof buf, 0)) > 0;) out.emplace_back(buf, static_cast<std::size_t>(n));
    return out;
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
};

struct EnvGuard {
  EnvGuard(const std::string& socket, const char* usec, const char* pid) {
    ::setenv("NOTIFY_SOCKET", socket.c_str(), 1);
    if (usec != nullptr) ::setenv("WATCHDOG_USEC", usec, 1); else ::unsetenv("WATCHDOG_USEC");
    if (pid != nullptr) ::setenv("WATCHDOG_PID", pid, 1); else ::unsetenv("WATCHDOG_PID");
  }
  ~EnvGuard() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
  }
};

TEST(SystemdNotify, ReadyWatchdogAndStoppingReachTheAbstractSocket) {
  const std::string name = "@commap-notify-test-" + std::to_string(::getpid());
  NotifyServer server(name);
  ASSERT_TRUE(server.bound());
  EnvGuard env(name, "1000000", nullptr);  // WatchdogSec=1s
  SystemdNotifier n;
  ASSERT_TRUE(n.active());
  EXPECT_EQ(n.watchdog_period(), kNanosPerSecond);
  n.ready();
  // 50 Hz for 2 s: a ping every 250 ms, so 8 (the first at once).
  std::uint64_t allocations = 0;
  for (int i = 0; i < 100; ++i) {
    test::HeapTripwire wire(test::HeapTripwire::Mode::kCount);
    n.keepalive(static_cast<Nanos>(i) * 20 * kNanosPerMilli);
    allocations += wire.violations();
  }
  n.stopping();
  const std::vector<std::string> got = server.take();
  ASSERT_EQ(got.size(), 10u);
  EXPECT_EQ(got.front(), "READY=1");
  for (std::size_t i = 1; i + 1 < got.size(); ++i) EXPECT_EQ(got[i], "WATCHDOG=1");
  EXPECT_EQ(got.back(), "STOPPING=1");
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(n.failed(), 0u);
}

TEST(SystemdNotify, PathSocketWithoutWatchdogSendsNoPings) {
  const std::string path = ::testing::TempDir() + "commap-notify-" + std::to_string(::getpid());
  ::unlink(path.c_str());
  NotifyServer server(path);
  ASSERT_TRUE(server.bound());
  EnvGuard env(path, nullptr, nullptr);
  SystemdNotifier n;
  ASSERT_TRUE(n.active());
  EXPECT_EQ(n.watchdog_period(), 0);
  n.ready();
  for (int i = 0; i < 50; ++i) n.keepalive(static_cast<Nanos>(i) * kNanosPerSecond);
  EXPECT_EQ(server.take(), std::vector<std::string>{"READY=1"});
  ::unlink(path.c_str());
}

TEST(SystemdNotify, AWatchdogForAnotherProcessIsNotOurs) {
  const std::string name = "@commap-notify-pid-" + std::to_string(::getpid());
  NotifyServer server(name);
  ASSERT_TRUE(server.bound());
  EnvGuard env(name, "1000000", std::to_string(::getpid() + 1).c_str());
  SystemdNotifier n;
  EXPECT_EQ(n.watchdog_period(), 0);
  n.keepalive(0);
  EXPECT_TRUE(server.take().empty());
}

TEST(SystemdNotify, OutsideSystemdEverythingIsANoOp) {
  ::unsetenv("NOTIFY_SOCKET");
  SystemdNotifier n;
  EXPECT_FALSE(n.active());
  n.ready();
  n.keepalive(0);
  n.stopping();
  EXPECT_EQ(n.sent(), 0u);
  EXPECT_EQ(n.failed(), 0u);
}

}  // namespace
}  // namespace commap::hal
