// Test helper for make ros-check: receives pose datagrams on UDP and runs each through the
// firmware's own parser and pose source (hal/pose/), printing one JSON line per datagram with
// the receive time on CLOCK_MONOTONIC, so the test checks the bridge against the C++ code.
//   pose_listen ROBOT_ID MAX_AGE_MS   prints "port N", then a line per datagram until stdin ends
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "hal/pose/external_pose_source.hpp"
#include "hal/pose/pose_datagram.hpp"

namespace {

commap::hal::Nanos monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<commap::hal::Nanos>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: pose_listen ROBOT_ID MAX_AGE_MS\n");
    return 2;
  }
  commap::hal::ExternalPoseConfig cfg;
  cfg.robot_id = std::atoi(argv[1]);
  cfg.max_age = static_cast<commap::hal::Nanos>(std::atoi(argv[2])) * 1000000;
  commap::hal::ExternalPoseSource source(cfg);

  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    std::perror("pose_listen: socket");
    return 1;
  }
  std::printf("port %d\n", ntohs(a.sin_port));
  std::fflush(stdout);
  pollfd fds[2] = {{fd, POLLIN, 0}, {0, POLLIN, 0}};
  for (;;) {
    if (::poll(fds, 2, -1) < 0) continue;
    if (fds[1].revents != 0) return 0;  // the test closed our stdin: done
    if ((fds[0].revents & POLLIN) == 0) continue;
    std::uint8_t buf[256];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    const commap::hal::Nanos now = monotonic_ns();
    if (n < 0) continue;
    const std::span<const std::uint8_t> bytes(buf, static_cast<std::size_t>(n));
    const auto d = commap::hal::decode_pose_datagram(bytes);
    const auto verdict = source.on_datagram(bytes, now);
    const auto served = source.pose(now);
    const auto& p = d.pose;
    std::printf("{\"recv_ns\": %lld, \"bytes\": %zd, \"error\": \"%s\", \"source_error\": \"%s\", \"served\": %s, "
                "\"robot\": %d, \"stamp_ns\": %lld, \"x\": %.17g, \"y\": %.17g, \"yaw\": %.17g, "
                "\"cov\": [%.17g, %.17g, %.17g, %.17g, %.17g, %.17g]}\n",
                static_cast<long long>(now), n, commap::hal::describe(d.error), commap::hal::describe(verdict),
                served ? "true" : "false", p.robot_id, static_cast<long long>(p.stamp_ns), p.x, p.y, p.yaw,
                p.covariance[0], p.covariance[1], p.covariance[2], p.covariance[3], p.covariance[4], p.covariance[5]);
    std::fflush(stdout);
  }
}
