// What the bench needs of the operating system: a free loopback UDP port, starting a program with
// its output into a log file and extra environment variables, and a systemd-style notify socket.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace commap::sitl {

// A free UDP port on 127.0.0.1 (bound and released: the robot binds it a moment later); 0 if none.
std::uint16_t free_udp_port();

// Starts argv[0] with argv, stdout and stderr appended to `log`, the environment plus `env`
// ("NAME=value"). Returns the pid, or -1.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& log, const std::vector<std::string>& env);

// A bound, non-blocking AF_UNIX datagram socket in the abstract namespace under `name` (what
// $NOTIFY_SOCKET then names as "@name"); -1 on failure.
int open_notify_socket(const std::string& name);

}  // namespace commap::sitl
