// What the tests of the robot binary share: a one-robot config on loopback (a PM leader whose
// follower never comes, or with keys changed), starting `build/commap` with its log, reading the
// report's counters, and running the bench (`build/commap-sitl`) with its summary.csv.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/vec2.hpp"
#include "hal/fake/fake_rssi.hpp"
#include "tests/tools/run_tool.hpp"

namespace commap::test {

// A free UDP port on loopback (bound and released: the robots bind it a moment later).
inline std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  std::uint16_t port = 0;
  if (fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
    port = ntohs(a.sin_port);
  }
  if (fd >= 0) ::close(fd);
  return port;
}

inline std::string mac_text(int id) {
  const hal::MacAddress m = hal::fake::sim_mac(id);
  char buf[18];
  std::snprintf(buf, sizeof buf, "%02x:%02x:%02x:%02x:%02x:%02x", m[0], m[1], m[2], m[3], m[4], m[5]);
  return buf;
}

inline constexpr const char* kTestTeamKey = "00112233445566778899aabbccddeeff0123456789abcdef0f1e2d3c4b5a6978\n";

struct RobotSetup {
  int id = 0;
  Vec2 start;
  double minutes = 0.4;
  std::uint16_t radio_port = 0, peer_port = 0, feed_port = 0;
  std::string serial, output, config;
  std::string robot_extra;  // more [robot] keys, one per line
};

// Robot `id` of a PM pair (0 leads 1) on loopback with a signal feed.
inline std::string config_text(const RobotSetup& r) {
  std::string t;
  t += "[robot]\nid = " + std::to_string(r.id) + "\nserial = \"" + r.serial + "\"\nmap = \"office\"\n";
  t += "team_key = \"team.key\"\noutput = \"" + r.output + "\"\n" + r.robot_extra + "\n";
  t += "[mission]\nstrategy = \"pm\"\nseed = 5\nstart = { x = " + std::to_string(r.start.x) +
       ", y = " + std::to_string(r.start.y) + ", yaw = 0.0 }\n\n";
  t += "[mission.limits]\nminutes = " + std::to_string(r.minutes) + "\ncandidates = 2000\n\n";
  for (int id = 0; id < 2; ++id) {
    t += "[[team.members]]\nid = " + std::to_string(id) + "\nmac = \"" + mac_text(id) + "\"\nrole = \"" +
         (id == 0 ? "leader" : "follower") + "\"\npartner = " + std::to_string(1 - id) + "\n\n";
  }
  t += "[radio]\nbind = \"127.0.0.1\"\nport = " + std::to_string(r.radio_port) +
       "\ndestination = \"127.0.0.1\"\ndestination_port = " + std::to_string(r.peer_port) + "\n\n";
  t += "[wifi]\nrssi = \"feed:" + std::to_string(r.feed_port) + "\"\n";
  return t;
}

// Starts `commap ARGS...` with stdout and stderr into `log` and `env` ("NAME=value") added.
inline pid_t spawn_commap(const std::vector<std::string>& args, const std::string& log,
                          const std::vector<std::string>& env = {}) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  const std::string exe = tool_path("commap").string();
  std::vector<char*> argv = {const_cast<char*>(exe.c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> envs;
  for (char** e = ::environ; *e != nullptr; ++e) envs.push_back(*e);
  for (const std::string& e : env) envs.push_back(e);
  std::vector<char*> envp;
  for (std::string& e : envs) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  if (::posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), envp.data()) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

// The first number after `label ` in the report, or nullopt (a hand parser: std::regex trips
// GCC 12's maybe-uninitialized warning under AddressSanitizer).
inline std::optional<std::uint64_t> counter(const std::string& report, const std::string& label) {
  const std::string key = label + " ";
  for (std::size_t at = report.find(key); at != std::string::npos; at = report.find(key, at + 1)) {
    std::size_t d = at + key.size(), e = d;
    while (e < report.size() && report[e] >= '0' && report[e] <= '9') ++e;
    if (e > d) return std::stoull(report.substr(d, e - d));
  }
  return std::nullopt;
}

inline bool alive(pid_t pid, int& status) {
  if (pid <= 0) return false;
  return ::waitpid(pid, &status, WNOHANG) == 0;
}

// commap-sitl run with `args` from the folder `cwd`, its output in dir/sitl.txt; while it runs,
// the first `watch` file that appears is copied (e.g. SIGUSR1's mid-run report).
struct SitlRun {
  int status = -1;
  std::string out;
  std::string watched;
};
inline SitlRun run_sitl(const std::string& args, const std::string& dir, const std::string& cwd, double timeout_s,
                        const std::string& watch = "") {
  SitlRun r;
  const std::string log = dir + "/sitl.txt";
  const std::string cmd = "cd '" + cwd + "' && exec '" + tool_path("commap-sitl").string() + "' " + args + " > '" + log +
                          "' 2>&1";
  std::vector<char*> argv = {const_cast<char*>("/bin/sh"), const_cast<char*>("-c"), const_cast<char*>(cmd.c_str()),
                             nullptr};
  pid_t pid = -1;
  if (::posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv.data(), ::environ) != 0) return r;
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  while (::waitpid(pid, &st, WNOHANG) == 0) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &st, 0);
      r.out = slurp(log) + "\n(commap-sitl killed after " + std::to_string(timeout_s) + " s)";
      return r;
    }
    if (!watch.empty() && r.watched.empty() && std::filesystem::exists(watch)) r.watched = slurp(watch);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(log);
  return r;
}

// Robot `id`'s row of the bench's summary.csv, split at the commas (empty when absent). Columns:
// robot, end, fault, mode, distance_m, readings, censored, map, speed_at_end_m_s, stop_after_helper_s,
// pose_lost (times, from the report; -1 without one).
inline std::vector<std::string> summary_row(const std::string& csv, int id) {
  std::size_t at = csv.find('\n');
  while (at != std::string::npos && at + 1 < csv.size()) {
    const std::size_t end = csv.find('\n', at + 1);
    const std::string line = csv.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1);
    std::vector<std::string> f;
    for (std::size_t p = 0;;) {
      const std::size_t q = line.find(',', p);
      f.push_back(line.substr(p, q == std::string::npos ? std::string::npos : q - p));
      if (q == std::string::npos) break;
      p = q + 1;
    }
    if (!f.empty() && f[0] == std::to_string(id)) return f;
    at = end;
  }
  return {};
}

}  // namespace commap::test
