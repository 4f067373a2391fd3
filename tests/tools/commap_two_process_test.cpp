// The real robot binary, twice: two `commap` processes (a PM leader and its follower) on
// loopback UDP, each driving a Kobuki emulator over a real pty, each taking its RSSI from a
// signal feed (wifi.rssi = "feed:PORT"). This test process is their world: it steps the
// emulators in real time, knows each robot's true pose (its start composed with the emulator's
// motion), and sends each robot the seed model's signal from the other. The robots run a short
// mission and stop by themselves; their reports and the leader's map show authenticated
// datagrams, readings both ways, a plan, an acked directive and a map with both robots' readings.
// One forged datagram is sent to the follower mid-run and must be counted as forged; SIGUSR1
// mid-run must give the leader's report file while it runs.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/rng.hpp"
#include "estimation/comm_map.hpp"
#include "estimation/map_file.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/fake/fake_rssi.hpp"
#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pty.hpp"
#include "hal/fake/signal_feed.hpp"
#include "hal/fake/true_signal.hpp"
#include "hal/radio_frame.hpp"
#include "planning/environments.hpp"
#include "tests/support/team_starts.hpp"
#include "planning/free_space.hpp"
#include "tests/tools/run_tool.hpp"

namespace commap {
namespace {

constexpr double kMinutes = 0.4;         // the mission; then 10 s of final merge
constexpr double kTimeoutS = 150.0;      // generous: two cores shared with builds
constexpr double kFeedPeriodS = 0.05;    // the world's signal feed, 20 Hz
constexpr double kForgeAtS = 10.0;       // when the forged datagram goes to the follower
constexpr double kReportAtS = 8.0;       // when the leader is asked for its report (SIGUSR1)

// A free UDP port on loopback (bound and released: the robots bind it a moment later).
std::uint16_t free_udp_port() {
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

std::string mac_text(int id) {
  const hal::MacAddress m = hal::fake::sim_mac(id);
  char buf[18];
  std::snprintf(buf, sizeof buf, "%02x:%02x:%02x:%02x:%02x:%02x", m[0], m[1], m[2], m[3], m[4], m[5]);
  return buf;
}

struct RobotSetup {
  int id = 0;
  Vec2 start;
  std::uint16_t radio_port = 0, peer_port = 0, feed_port = 0;
  std::string serial, output, config;
};

std::string config_text(const RobotSetup& r) {
  std::string t;
  t += "[robot]\nid = " + std::to_string(r.id) + "\nserial = \"" + r.serial + "\"\nmap = \"office\"\n";
  t += "team_key = \"team.key\"\noutput = \"" + r.output + "\"\n\n";
  t += "[mission]\nstrategy = \"pm\"\nseed = 5\nstart = { x = " + std::to_string(r.start.x) +
       ", y = " + std::to_string(r.start.y) + ", yaw = 0.0 }\n\n";
  t += "[mission.limits]\nminutes = " + std::to_string(kMinutes) + "\ncandidates = 2000\n\n";
  for (int id = 0; id < 2; ++id) {
    t += "[[team.members]]\nid = " + std::to_string(id) + "\nmac = \"" + mac_text(id) + "\"\nrole = \"" +
         (id == 0 ? "leader" : "follower") + "\"\npartner = " + std::to_string(1 - id) + "\n\n";
  }
  t += "[radio]\nbind = \"127.0.0.1\"\nport = " + std::to_string(r.radio_port) +
       "\ndestination = \"127.0.0.1\"\ndestination_port = " + std::to_string(r.peer_port) + "\n\n";
  t += "[wifi]\nrssi = \"feed:" + std::to_string(r.feed_port) + "\"\n";
  return t;
}

// Starts `commap --config FILE` with stdout and stderr into `log`.
pid_t spawn_commap(const std::string& config, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  const std::string exe = test::tool_path("commap").string();
  std::vector<char*> argv = {const_cast<char*>(exe.c_str()), const_cast<char*>("--config"),
                             const_cast<char*>(config.c_str()), nullptr};
  pid_t pid = -1;
  if (::posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), ::environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

void send_udp(int fd, std::uint16_t port, std::span<const std::uint8_t> bytes) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  (void)::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
}

// A datagram that passes every check before the tag (radio frame, size, version, a known
// sender: the leader, as the follower's radio expects) and then carries random bytes.
std::vector<std::uint8_t> forged_datagram(SplitMix64& rng) {
  std::vector<std::uint8_t> payload(firmware::wire::kHeaderBytes + 40 + firmware::wire::kTagBytes);
  for (auto& b : payload) b = static_cast<std::uint8_t>(rng.next() & 0xff);
  payload[0] = firmware::wire::kWireVersion;
  payload[1] = 1;  // a state message
  payload[2] = 0;  // sender 0, little-endian
  payload[3] = 0;
  std::vector<std::uint8_t> frame(hal::kMaxRadioFrame);
  frame.resize(hal::encode_radio_frame(0, payload, frame));
  return frame;
}

// The first number after `label` in the report, or nullopt.
std::optional<std::uint64_t> counter(const std::string& report, const std::string& label) {
  std::smatch m;
  if (!std::regex_search(report, m, std::regex(label + " ([0-9]+)"))) return std::nullopt;
  return std::stoull(m[1].str());
}

bool alive(pid_t pid, int& status) {
  if (pid <= 0) return false;
  const pid_t r = ::waitpid(pid, &status, WNOHANG);
  return r == 0;
}

TEST(CommapTwoProcess, APmPairCompletesAShortMissionOverLoopback) {
  if (!std::filesystem::exists(test::tool_path("commap"))) {
    GTEST_SKIP() << "build/commap is not built (make build/commap)";
  }
  test::ScratchDir dir("two-process");

  // The world: the office, its free space, the seed's signal model.
  auto env = planning::load_environment("office");
  ASSERT_TRUE(env.ok()) << env.error().message;
  const planning::FreeSpace fs(env.value().grid);
  const std::vector<Vec2> starts = commap::test::corner_starts(fs, 2);
  ASSERT_EQ(starts.size(), 2u);
  const hal::fake::SeedSignal signal(env.value().grid, hal::fake::SignalParams{});
  hal::fake::NormalSource noise(11);

  // The bases: one emulator behind a pty each.
  std::array<hal::fake::KobukiEmulator, 2> emu;
  std::array<std::unique_ptr<hal::fake::KobukiEmulatorPty>, 2> pty;
  for (int i = 0; i < 2; ++i) {
    pty[i] = std::make_unique<hal::fake::KobukiEmulatorPty>(emu[i], dir("kobuki-" + std::to_string(i)).c_str());
    if (std::string(pty[i]->error()) != "") GTEST_SKIP() << "cannot open a pty: " << pty[i]->error();
  }

  test::spit(dir("team.key"), "00112233445566778899aabbccddeeff0123456789abcdef0f1e2d3c4b5a6978\n");
  std::array<RobotSetup, 2> robots;
  const std::uint16_t radio0 = free_udp_port(), radio1 = free_udp_port();
  for (int i = 0; i < 2; ++i) {
    RobotSetup& r = robots[i];
    r.id = i;
    r.start = starts[static_cast<std::size_t>(i)];
    r.radio_port = i == 0 ? radio0 : radio1;
    r.peer_port = i == 0 ? radio1 : radio0;
    r.feed_port = free_udp_port();
    r.serial = dir("kobuki-" + std::to_string(i));
    r.output = dir("out-" + std::to_string(i));
    r.config = dir("robot-" + std::to_string(i) + ".toml");
    ASSERT_NE(r.radio_port, 0);
    ASSERT_NE(r.feed_port, 0);
    test::spit(r.config, config_text(r));
  }
  ASSERT_NE(robots[0].radio_port, robots[1].radio_port);

  const int sock = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(sock, 0);
  std::array<pid_t, 2> pid{};
  for (int i = 0; i < 2; ++i) {
    pid[i] = spawn_commap(robots[i].config, dir("log-" + std::to_string(i) + ".txt"));
    ASSERT_GT(pid[i], 0) << "cannot start build/commap";
  }

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto elapsed_s = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  double stepped_s = 0.0, next_feed_s = 0.0;
  bool forged_sent = false, report_asked = false;
  std::string report_mid_run;  // the leader's report file, as SIGUSR1 left it mid-run
  std::array<int, 2> status{};
  std::array<bool, 2> running{true, true};
  SplitMix64 rng(3);
  auto true_pose = [&](int i) {
    const Pose2& e = emu[i].true_pose();  // the emulator's frame starts at 0, 0, 0
    const Vec2 s = robots[i].start;       // start yaw 0
    return Vec2{s.x + e.x, s.y + e.y};
  };
  while (running[0] || running[1]) {
    const double now = elapsed_s();
    if (now > kTimeoutS) {
      for (int i = 0; i < 2; ++i)
        if (running[i]) ::kill(pid[i], SIGKILL);
      for (int i = 0; i < 2; ++i)
        if (running[i]) ::waitpid(pid[i], &status[i], 0);
      FAIL() << "the robots did not stop within " << kTimeoutS << " s; logs:\n"
             << test::slurp(dir("log-0.txt")) << "\n----\n" << test::slurp(dir("log-1.txt"));
    }
    // The bases in real time, in steps of at most 10 ms.
    while (stepped_s + 0.010 <= now) {
      for (int i = 0; i < 2; ++i) emu[i].step(10 * hal::kNanosPerMilli);
      stepped_s += 0.010;
    }
    for (int i = 0; i < 2; ++i) pty[i]->pump();
    // The signal each robot receives from the other, below the cutoff: not heard.
    if (now >= next_feed_s) {
      next_feed_s = now + kFeedPeriodS;
      for (int rx = 0; rx < 2; ++rx) {
        const int tx = 1 - rx;
        const std::optional<double> s = signal.reading(true_pose(tx), true_pose(rx), tx, noise);
        if (!s) continue;
        hal::fake::SignalFeed feed;
        feed.count = 1;
        feed.entries[0] = {hal::fake::sim_mac(tx), *s};
        std::array<std::uint8_t, hal::fake::kMaxFeedBytes> buf{};
        const std::size_t n = hal::fake::encode_signal_feed(feed, buf);
        if (n > 0) send_udp(sock, robots[rx].feed_port, std::span(buf.data(), n));
      }
    }
    if (!forged_sent && now >= kForgeAtS) {
      const std::vector<std::uint8_t> f = forged_datagram(rng);
      ASSERT_FALSE(f.empty());
      send_udp(sock, robots[1].radio_port, f);
      forged_sent = true;
    }
    if (!report_asked && now >= kReportAtS) {
      ::kill(pid[0], SIGUSR1);
      report_asked = true;
    }
    const std::string report0 = robots[0].output + "/report-0.txt";
    if (report_asked && running[0] && report_mid_run.empty() && std::filesystem::exists(report0)) {
      report_mid_run = test::slurp(report0);
    }
    for (int i = 0; i < 2; ++i) running[i] = running[i] && alive(pid[i], status[i]);
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  ::close(sock);
  const double wall_s = elapsed_s();

  const std::array<std::string, 2> log = {test::slurp(dir("log-0.txt")), test::slurp(dir("log-1.txt"))};
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(WIFEXITED(status[i]) && WEXITSTATUS(status[i]) == 0)
        << "robot " << i << " status " << status[i] << "; log:\n" << log[i];
    EXPECT_NE(log[i].find("mission over"), std::string::npos) << log[i];
  }
  std::array<std::string, 2> report;
  for (int i = 0; i < 2; ++i) {
    report[i] = test::slurp(robots[i].output + "/report-" + std::to_string(i) + ".txt");
    ASSERT_FALSE(report[i].empty()) << "robot " << i << " wrote no report; log:\n" << log[i];
    SCOPED_TRACE("robot " + std::to_string(i) + " report:\n" + report[i]);
    EXPECT_GT(counter(report[i], "wire: accepted").value_or(0), 0u);
    EXPECT_GT(counter(report[i], "readings taken").value_or(0), 0u);
    EXPECT_GT(counter(report[i], "relayed in").value_or(0), 0u);
    // Rejections: only the forged datagram, and only at the follower.
    const std::string wire = report[i].substr(report[i].find("wire:"));
    const std::string wire_line = wire.substr(0, wire.find('\n'));
    if (i == 0) {
      EXPECT_EQ(wire_line.find(','), std::string::npos) << "the leader rejected datagrams: " << wire_line;
    } else {
      EXPECT_EQ(counter(wire_line, "forged \\(tag does not verify\\)"), std::optional<std::uint64_t>(1)) << wire_line;
      EXPECT_EQ(std::count(wire_line.begin(), wire_line.end(), ','), 1) << "other rejections: " << wire_line;
    }
  }
  // SIGUSR1 gave a report while the mission ran (the final one says "stopped").
  EXPECT_NE(report_mid_run.find("robot 0 (leader, pm): mode "), std::string::npos) << report_mid_run;
  EXPECT_EQ(report_mid_run.find("mode stopped"), std::string::npos) << report_mid_run;
  EXPECT_NE(report_mid_run.find("wire: accepted"), std::string::npos) << report_mid_run;
  // The leader planned and its follower acked a directive.
  EXPECT_GT(counter(report[0], "plans").value_or(0), 0u) << report[0];
  EXPECT_GT(counter(report[0], "acked").value_or(0), 0u) << report[0];
  // They drove.
  EXPECT_GT(std::hypot(emu[0].true_pose().x, emu[0].true_pose().y) + std::hypot(emu[1].true_pose().x, emu[1].true_pose().y),
            0.5);

  // The leader's map: a .cmap file holding readings taken by both robots; the follower has none.
  const std::string map_path = robots[0].output + "/map-0.cmap";
  ASSERT_TRUE(std::filesystem::exists(map_path)) << log[0];
  EXPECT_FALSE(std::filesystem::exists(robots[1].output + "/map-1.cmap"));
  auto map = estimation::CommMap::create(estimation::ModelConfig{});
  estimation::MapMeta meta;
  ASSERT_EQ(estimation::load_map_file(map_path, *map, meta), "");
  EXPECT_EQ(meta.env, "office");
  std::set<int> takers;
  for (const estimation::Reading& r : map->store().readings()) takers.insert(r.robot);
  EXPECT_EQ(takers, (std::set<int>{0, 1}));
  std::printf("two robots: %.1f s wall, %zu readings in the leader's map; taken %llu + %llu, relayed in %llu + %llu, "
              "plans %llu, directives acked %llu, driven %.1f + %.1f m\n",
              wall_s, map->store().readings().size(),
              static_cast<unsigned long long>(counter(report[0], "readings taken").value_or(0)),
              static_cast<unsigned long long>(counter(report[1], "readings taken").value_or(0)),
              static_cast<unsigned long long>(counter(report[0], "relayed in").value_or(0)),
              static_cast<unsigned long long>(counter(report[1], "relayed in").value_or(0)),
              static_cast<unsigned long long>(counter(report[0], "plans").value_or(0)),
              static_cast<unsigned long long>(counter(report[0], "acked").value_or(0)),
              std::hypot(emu[0].true_pose().x, emu[0].true_pose().y), std::hypot(emu[1].true_pose().x, emu[1].true_pose().y));
}

// SIGTERM stops a robot at once, mid-mission and before it heard its teammate: exit 0, the
// final report, and no map for a leader without readings (nothing to fit).
TEST(CommapTwoProcess, SigtermStopsALeaderWithItsReportAndMap) {
  if (!std::filesystem::exists(test::tool_path("commap"))) {
    GTEST_SKIP() << "build/commap is not built (make build/commap)";
  }
  test::ScratchDir dir("sigterm");
  hal::fake::KobukiEmulator emu;
  hal::fake::KobukiEmulatorPty pty(emu, dir("kobuki-0").c_str());
  if (std::string(pty.error()) != "") GTEST_SKIP() << "cannot open a pty: " << pty.error();
  test::spit(dir("team.key"), "00112233445566778899aabbccddeeff0123456789abcdef0f1e2d3c4b5a6978\n");
  RobotSetup r;
  r.start = {1.5, 1.5};
  r.radio_port = free_udp_port();
  r.peer_port = free_udp_port();
  r.feed_port = free_udp_port();
  r.serial = dir("kobuki-0");
  r.output = dir("out-0");
  r.config = dir("robot-0.toml");
  test::spit(r.config, config_text(r));
  const pid_t pid = spawn_commap(r.config, dir("log-0.txt"));
  ASSERT_GT(pid, 0);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto elapsed_s = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  double stepped_s = 0.0, term_at_s = -1.0, stopped_after_s = -1.0;
  int status = 0;
  bool running = true;
  while (running) {
    const double now = elapsed_s();
    if (now > 60.0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      FAIL() << "no exit after SIGTERM; log:\n" << test::slurp(dir("log-0.txt"));
    }
    while (stepped_s + 0.010 <= now) {
      emu.step(10 * hal::kNanosPerMilli);
      stepped_s += 0.010;
    }
    pty.pump();
    // Once it runs (the log says so), give it two seconds, then SIGTERM.
    if (term_at_s < 0 && test::slurp(dir("log-0.txt")).find("running") != std::string::npos) term_at_s = now + 2.0;
    if (term_at_s >= 0 && now >= term_at_s && stopped_after_s < 0) {
      ::kill(pid, SIGTERM);
      stopped_after_s = now;
    }
    running = alive(pid, status);
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  const double exit_s = elapsed_s() - stopped_after_s;
  const std::string log = test::slurp(dir("log-0.txt"));
  ASSERT_GE(stopped_after_s, 0.0) << "it exited before SIGTERM; log:\n" << log;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status << "; log:\n" << log;
  EXPECT_LT(exit_s, 5.0) << "SIGTERM took " << exit_s << " s";
  EXPECT_NE(log.find("stopped (signal)"), std::string::npos) << log;
  const std::string report = test::slurp(r.output + "/report-0.txt");
  EXPECT_NE(report.find("robot 0 (leader, pm): mode stopped"), std::string::npos) << report;
  EXPECT_NE(log.find("no readings, so no final map"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(r.output + "/map-0.cmap"));
}

}  // namespace
}  // namespace commap
