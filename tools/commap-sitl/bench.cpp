// The bench run (tools/commap-sitl/bench.hpp). One thread: each pass steps the emulators up to
// the wall clock, moves the pty bytes, sends the signal feed, injects the faults that are due,
// reads the notify sockets, plays systemd (watchdog, stop helper) and reaps the processes.
#include "tools/commap-sitl/bench.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/file_io.hpp"
#include "common/rng.hpp"
#include "estimation/comm_map.hpp"
#include "estimation/map_file.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/fake/fake_rssi.hpp"
#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pty.hpp"
#include "hal/fake/signal_feed.hpp"
#include "hal/radio_frame.hpp"
#include "tools/commap-sim/outputs.hpp"
#include "tools/commap-sim/sim_world.hpp"
#include "tools/commap-sim/simulation.hpp"
#include "tools/commap-sitl/process.hpp"
#include "tools/commap-sitl/robot_toml.hpp"
#include "tools/lib/cli.hpp"

namespace commap::sitl {

namespace {

constexpr double kStepS = 0.010;          // emulator step (the base streams every 20 ms)
constexpr double kFeedPeriodS = 0.05;     // the world's signal feed, 20 Hz
constexpr double kTrajectoryS = 1.0;      // one trajectory point a second
constexpr double kFinalMergeS = 10.0;     // commap's final merge after the mission time
constexpr double kSlackS = 120.0;         // start-up, final fit and exit, on a loaded machine
constexpr double kAbortTimeoutS = 1.0;    // SIGABRT not obeyed within this: SIGKILL (TimeoutAbortSec)
constexpr double kStoppedSpeed = 1e-9;    // m/s: both wheels at zero
constexpr const char* kGroup = "239.255.77.77";  // the team's multicast group on loopback

struct Robot {
  int id = 0;
  Pose2 start;
  std::string dir, config, log;
  BenchLinks links;
  std::unique_ptr<hal::fake::KobukiEmulator> emu;
  std::unique_ptr<hal::fake::KobukiEmulatorPty> pty;
  int notify_fd = -1;
  pid_t pid = -1;
  bool running = false, ready = false, stopping = false, fault = false;
  // The bench's SIGTERM (its own SIGINT or SIGTERM passed on) reached it before READY=1: still
  // loading, before its handlers, so it ends by the signal, as asked, with nothing written.
  bool termed_starting = false;
  int status = 0;
  double last_ping_s = -1.0, abort_at_s = -1.0;
  double ended_s = -1.0, speed_at_end = 0.0;
  pid_t helper = -1;
  double helper_s = -1.0, stopped_s = -1.0;
  int helper_status = 0;
  std::vector<Vec2> trajectory;
  double distance_m = 0.0;
  std::string cause;  // how the process ended, in words
};

double elapsed_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The emulator's frame starts at (0, 0, 0) where the robot starts: its true pose in the map.
Vec2 true_position(const Robot& r) {
  const Pose2& e = r.emu->true_pose();
  const double c = std::cos(r.start.yaw), s = std::sin(r.start.yaw);
  return {r.start.x + c * e.x - s * e.y, r.start.y + s * e.x + c * e.y};
}

double base_speed(const Robot& r) {
  return std::max(std::fabs(r.emu->left_speed_m_s()), std::fabs(r.emu->right_speed_m_s()));
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string describe_status(int st) {
  if (WIFEXITED(st)) return "exit " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) return std::string("killed by ") + ::sigabbrev_np(WTERMSIG(st));
  return "status " + std::to_string(st);
}

// A datagram that passes every check before the tag (radio frame, size, version, a teammate as
// sender) and carries random bytes: the robot must count it as forged.
std::vector<std::uint8_t> forged_datagram(int sender, SplitMix64& rng) {
  std::vector<std::uint8_t> payload(firmware::wire::kHeaderBytes + 40 + firmware::wire::kTagBytes);
  for (auto& b : payload) b = static_cast<std::uint8_t>(rng.next() & 0xff);
  payload[0] = firmware::wire::kWireVersion;
  payload[1] = 1;  // a state message
  payload[2] = static_cast<std::uint8_t>(sender & 0xff);
  payload[3] = static_cast<std::uint8_t>(sender >> 8);
  std::vector<std::uint8_t> frame(hal::kMaxRadioFrame);
  frame.resize(hal::encode_radio_frame(sender, payload, frame));
  return frame;
}

void send_udp(int fd, const std::string& address, std::uint16_t port, std::span<const std::uint8_t> bytes) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  ::inet_pton(AF_INET, address.c_str(), &a.sin_addr);
  a.sin_port = htons(port);
  (void)::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
}

// 64 hexadecimal digits from the seed: the bench team's key (a real team makes one from
// /dev/urandom; the bench's is reproducible).
std::string team_key_text(std::uint64_t seed) {
  SplitMix64 g(splitmix64_mix(seed ^ 0x5177be7c4c0ffeeULL));
  std::string t;
  char b[17];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(g.next()));
    t += b;
  }
  return t + "\n";
}

std::string commap_path(const SitlOptions& o) {
  if (!o.commap.empty()) return o.commap;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return (exe.parent_path() / "commap").string();
}

// The report line "robot N (role, strategy): mode M ..." and the counters the summary prints.
std::string report_mode(const std::string& report) {
  const auto at = report.find(": mode ");
  if (at == std::string::npos) return "?";
  const auto end = report.find_first_of(",\n ", at + 7);
  return report.substr(at + 7, end == std::string::npos ? std::string::npos : end - at - 7);
}

std::size_t csv_rows(const std::string& path) {
  const std::string t = slurp(path);
  std::size_t n = 0;
  for (char c : t) n += c == '\n';
  return n > 0 ? n - 1 : 0;  // the header
}

// SIGINT or SIGTERM to the bench: passed on to the robots (each then stops cleanly and writes its
// outputs), and the bench ends with 130 or 143 once they have.
std::atomic<int> g_signal{0};
extern "C" void on_signal(int s) { g_signal.store(s); }

// Progress lines on stdout, each with the bench's wall time.
struct Progress {
  std::chrono::steady_clock::time_point t0;
  bool quiet = false;
  __attribute__((format(printf, 2, 3))) void operator()(const char* fmt, ...) const {
    if (quiet) return;
    std::printf("[%6.1f s] ", elapsed_since(t0));
    va_list ap;
    va_start(ap, fmt);
    std::vprintf(fmt, ap);
    va_end(ap);
    std::printf("\n");
    std::fflush(stdout);
  }
};

}  // namespace

int run_bench(const SitlOptions& o) {
  const sim::SimOptions& team = o.team;
  const int n = team.robots;
  sim::WorldSettings ws;
  ws.env = team.env;
  ws.signal_file = team.signal_file;
  ws.signal_settings = team.signal_settings;
  ws.robots = n;
  ws.seed = team.seed;
  ws.test_pairs = 0;  // the bench scores nothing: the leaders' maps are the result
  auto loaded = sim::SimWorld::load(ws);
  if (!loaded) {
    // After this program's name, as its other messages: the loader is commap-sim's, the
    // program is not (issue 21: it printed "commap-sim: --env: ...").
    std::fprintf(stderr, "commap-sitl: %s\n", loaded.error().message.c_str());
    return tools::exit_status(loaded.error());
  }
  auto world = std::move(loaded.value());
  if (const Status st = sim::prepare_out_dir(o.out_dir); !st) {
    std::fprintf(stderr, "commap-sitl: %s\n", st.error().message.c_str());
    return tools::kExitBadInput;
  }
  const std::string exe = commap_path(o);
  std::error_code exe_ec;
  // A folder passes access(X_OK), and its spawn then failed as "cannot start DIR", no reason given.
  if (::access(exe.c_str(), X_OK) != 0 || !std::filesystem::is_regular_file(exe, exe_ec)) {
    std::fprintf(stderr, "commap-sitl: %s: not an executable robot binary (make build/commap, or --commap)\n", exe.c_str());
    return tools::kExitBadInput;
  }
  // A process that SIGABRT ends (the watchdog) leaves no core file in the bench's folders.
  const rlimit no_core{0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);

  const std::string key_path = o.out_dir + "/team.key";
  if (const Status st = write_text(key_path, team_key_text(team.seed)); !st) {
    std::fprintf(stderr, "commap-sitl: %s\n", st.error().message.c_str());
    return tools::kExitBadInput;
  }
  const bool multicast = n > 2;
  const std::uint16_t group_port = multicast ? free_udp_port() : 0;
  std::vector<Robot> robots(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    Robot& r = robots[static_cast<std::size_t>(i)];
    r.id = i;
    r.start = world->starts()[static_cast<std::size_t>(i)];
    r.dir = o.out_dir + "/robot-" + std::to_string(i);
    std::error_code ec;
    std::filesystem::remove_all(r.dir, ec);  // a previous run's files are not this run's
    std::filesystem::create_directories(r.dir, ec);
    if (ec) {
      std::fprintf(stderr, "commap-sitl: %s: cannot create the folder: %s\n", r.dir.c_str(), ec.message().c_str());
      return tools::kExitBadInput;
    }
    r.config = r.dir + "/robot.toml";
    r.log = r.dir + "/log.txt";
    // A shipped name as it is (the robot finds planning/envs itself); a map YAML by its full
    // path, since the config's relative paths resolve against its own folder.
    r.links.map = team.env.ends_with(".yaml") ? std::filesystem::absolute(team.env).string() : team.env;
    r.links.feed_port = free_udp_port();
    r.links.fifo_priority = o.fifo_priority;
    if (multicast) {
      r.links.radio_bind = r.links.radio_destination = kGroup;
      r.links.radio_port = r.links.radio_destination_port = group_port;
      r.links.multicast_interface = "127.0.0.1";
    } else {
      r.links.radio_bind = r.links.radio_destination = "127.0.0.1";
      r.links.radio_port = free_udp_port();
    }
    if (r.links.feed_port == 0 || (!multicast && r.links.radio_port == 0) || (multicast && group_port == 0)) {
      std::fprintf(stderr, "commap-sitl: no free UDP port on 127.0.0.1\n");
      return tools::kExitBadInput;
    }
    r.emu = std::make_unique<hal::fake::KobukiEmulator>();
    r.pty = std::make_unique<hal::fake::KobukiEmulatorPty>(*r.emu, (r.dir + "/kobuki").c_str());
    if (r.pty->error()[0] != '\0') {
      std::fprintf(stderr, "commap-sitl: robot %d: cannot open a pty for its Kobuki: %s\n", i, r.pty->error());
      return tools::kExitBadInput;
    }
    r.trajectory.push_back({r.start.x, r.start.y});
  }
  // Two robots talk unicast, each to the other; a lone robot to itself (its own datagrams are dropped).
  if (!multicast)
    for (Robot& r : robots) r.links.radio_destination_port = robots[static_cast<std::size_t>((r.id + 1) % n)].links.radio_port;
  for (Robot& r : robots) {
    firmware::MissionConfig m = sim::mission_config(team, *world, r.id);
    m.seed &= (std::uint64_t{1} << 62) - 1;  // a TOML integer is signed 64-bit
    if (const Status st = write_text(r.config, robot_toml(m, r.links)); !st) {
      std::fprintf(stderr, "commap-sitl: %s\n", st.error().message.c_str());
      return tools::kExitBadInput;
    }
  }

  // SIGINT and SIGTERM are caught before the first robot starts: a Ctrl-C once a robot exists
  // must reach the loop below, which passes it on (caught later, it killed the bench and left
  // the robots running; CommapSitl.SigintWhileTheRobotsStartIsAnInterruptionNotAFailure). A
  // spawned robot starts with the default dispositions (exec resets caught signals).
  struct sigaction sa {};
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = on_signal;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  const std::string tag = "commap-sitl-" + std::to_string(::getpid()) + "-";
  for (Robot& r : robots) {
    std::vector<std::string> env;
    // NOTIFY_SOCKET always, as systemd gives a Type=notify unit with or without WatchdogSec: the
    // bench needs READY=1 to know a robot has its signal handlers (--report-at waits for it);
    // WATCHDOG_USEC only with a watchdog, so --watchdog 0 gets no pings and no watchdog.
    r.notify_fd = open_notify_socket(tag + std::to_string(r.id));
    if (r.notify_fd < 0) {
      std::fprintf(stderr, "commap-sitl: robot %d: cannot open its notify socket\n", r.id);
      return tools::kExitBadInput;
    }
    env.push_back("NOTIFY_SOCKET=@" + tag + std::to_string(r.id));
    if (o.watchdog_s > 0.0) env.push_back("WATCHDOG_USEC=" + std::to_string(std::llround(o.watchdog_s * 1e6)));
    r.pid = spawn_logged({exe, "--config", r.config}, r.log, env);
    if (r.pid <= 0) {
      std::fprintf(stderr, "commap-sitl: cannot start %s\n", exe.c_str());
      for (Robot& q : robots)
        if (q.pid > 0) ::kill(q.pid, SIGKILL);
      return tools::kExitBadInput;
    }
    r.running = true;
  }
  if (!o.quiet) {
    std::printf("commap-sitl: %d robots (%s, %s, %.4g min) over %s, outputs in %s/robot-ID/\n", n,
                sim::strategy_name(team.strategy), world->name().c_str(), team.minutes,
                multicast ? "loopback multicast" : "loopback unicast", o.out_dir.c_str());
    std::fflush(stdout);
  }

  const int sock = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (sock >= 0 && multicast) {
    in_addr lo{};
    ::inet_pton(AF_INET, "127.0.0.1", &lo);
    (void)::setsockopt(sock, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo);
  }
  hal::fake::NormalSource noise(sim::stream_seed(team.seed, sim::Stream::kLinkNoise));
  SplitMix64 forge_rng(sim::stream_seed(team.seed, sim::Stream::kMedium));
  std::vector<bool> kill_done(o.kills.size()), stop_done(o.sigstops.size()), cont_done(o.sigconts.size()),
      forge_done(o.forged.size()),
      report_done(o.reports_at.size());
  const double timeout_s = team.minutes * 60.0 + kFinalMergeS + kSlackS;
  const auto t0 = std::chrono::steady_clock::now();
  double stepped_s = 0.0, next_feed_s = 0.0, next_traj_s = kTrajectoryS, next_progress_s = o.progress_s;
  bool timed_out = false;
  const Progress say{t0, o.quiet};
  bool forwarded = false;
  auto busy = [&] {
    for (const Robot& r : robots)
      if (r.running || r.helper > 0) return true;
    return false;
  };
  while (busy()) {
    const double now = elapsed_since(t0);
    if (g_signal.load() != 0 && !forwarded) {
      forwarded = true;
      say("%s: stopping every robot (SIGTERM)", ::sigabbrev_np(g_signal.load()));
      for (Robot& r : robots)
        if (r.running) {
          r.termed_starting = !r.ready;
          ::kill(r.pid, SIGCONT);  // a stopped one too
          ::kill(r.pid, SIGTERM);
        }
    }
    if (now > timeout_s && !timed_out) {
      timed_out = true;
      say("timeout: the robots did not stop within %.0f s; killing them", timeout_s);
      for (Robot& r : robots)
        if (r.running) ::kill(r.pid, SIGKILL);
    }
    // The bases in real time, in steps of at most 10 ms.
    while (stepped_s + kStepS <= now) {
      for (Robot& r : robots) {
        const Vec2 before = true_position(r);
        r.emu->step(static_cast<hal::Nanos>(kStepS * 1e9));
        const Vec2 after = true_position(r);
        r.distance_m += std::hypot(after.x - before.x, after.y - before.y);
      }
      stepped_s += kStepS;
    }
    for (Robot& r : robots) r.pty->pump();
    if (now >= next_traj_s) {
      next_traj_s += kTrajectoryS;
      for (Robot& r : robots) r.trajectory.push_back(true_position(r));
    }
    // Each robot hears each teammate with the world's signal between their true positions.
    if (now >= next_feed_s && sock >= 0) {
      next_feed_s = now + kFeedPeriodS;
      for (const Robot& rx : robots) {
        if (!rx.running) continue;
        hal::fake::SignalFeed feed;
        for (const Robot& tx : robots) {
          if (tx.id == rx.id || feed.count == hal::fake::kMaxFeedPeers) continue;
          const auto s = world->signal().reading(true_position(tx), true_position(rx), tx.id, noise);
          if (s) feed.entries[feed.count++] = {hal::fake::sim_mac(tx.id), *s};
        }
        std::array<std::uint8_t, hal::fake::kMaxFeedBytes> buf{};
        if (const std::size_t len = hal::fake::encode_signal_feed(feed, buf); len > 0)
          send_udp(sock, "127.0.0.1", rx.links.feed_port, std::span(buf.data(), len));
      }
    }
    // The faults, each once at its minute.
    const double minute = now / 60.0;
    for (std::size_t k = 0; k < o.kills.size(); ++k) {
      Robot& r = robots[static_cast<std::size_t>(o.kills[k].robot)];
      if (kill_done[k] || minute < o.kills[k].minute) continue;
      kill_done[k] = true;
      if (!r.running) continue;
      r.fault = true;
      say("fault: kill -9 robot %d (its base at %.2f m/s)", r.id, base_speed(r));
      ::kill(r.pid, SIGKILL);
    }
    for (std::size_t k = 0; k < o.sigstops.size(); ++k) {
      Robot& r = robots[static_cast<std::size_t>(o.sigstops[k].robot)];
      if (stop_done[k] || minute < o.sigstops[k].minute) continue;
      stop_done[k] = true;
      if (!r.running) continue;
      r.fault = true;
      say("fault: SIGSTOP robot %d (its base at %.2f m/s)", r.id, base_speed(r));
      ::kill(r.pid, SIGSTOP);
    }
    for (std::size_t k = 0; k < o.sigconts.size(); ++k) {
      Robot& r = robots[static_cast<std::size_t>(o.sigconts[k].robot)];
      if (cont_done[k] || minute < o.sigconts[k].minute) continue;
      cont_done[k] = true;
      if (!r.running) continue;
      say("fault: SIGCONT robot %d (its base at %.2f m/s)", r.id, base_speed(r));
      ::kill(r.pid, SIGCONT);
    }
    for (std::size_t k = 0; k < o.forged.size(); ++k) {
      const Robot& r = robots[static_cast<std::size_t>(o.forged[k].robot)];
      if (forge_done[k] || minute < o.forged[k].minute || sock < 0) continue;
      forge_done[k] = true;
      const std::vector<std::uint8_t> f = forged_datagram((r.id + 1) % n, forge_rng);
      send_udp(sock, r.links.radio_bind, r.links.radio_port, f);
      say("fault: a forged datagram to robot %d%s", r.id, multicast ? " (the team's group: every robot gets it)" : "");
    }
    for (std::size_t k = 0; k < o.reports_at.size(); ++k) {
      if (report_done[k] || minute < o.reports_at[k]) continue;
      // A robot installs its SIGUSR1 handler before READY=1; before that the signal's default
      // action ends it, so --report-at 0 killed the whole team as it started. A due report
      // waits until every running robot is ready (one that ends while starting is not waited for).
      if (std::any_of(robots.begin(), robots.end(), [](const Robot& r) { return r.running && !r.ready; })) continue;
      report_done[k] = true;
      for (const Robot& r : robots)
        if (r.running) ::kill(r.pid, SIGUSR1);
      say("SIGUSR1 to every robot: reports in robot-ID/report-ID.txt");
    }
    // systemd's side of the notify protocol: READY, the watchdog pings, STOPPING.
    for (Robot& r : robots) {
      if (r.notify_fd < 0) continue;
      char msg[256];
      for (ssize_t got; (got = ::recv(r.notify_fd, msg, sizeof msg - 1, 0)) > 0;) {
        msg[got] = '\0';
        const std::string_view m(msg, static_cast<std::size_t>(got));
        if (m.find("READY=1") != std::string_view::npos && !r.ready) {
          r.ready = true;
          say("robot %d ready (pid %d)", r.id, static_cast<int>(r.pid));
        }
        if (m.find("WATCHDOG=1") != std::string_view::npos) r.last_ping_s = now;
        if (m.find("STOPPING=1") != std::string_view::npos) r.stopping = true;
      }
      const double since = now - std::max(r.last_ping_s, 0.0);
      if (o.watchdog_s > 0.0 && r.running && r.ready && !r.stopping && r.abort_at_s < 0 && r.last_ping_s >= 0 &&
          since > o.watchdog_s) {
        // As systemd on WatchdogSec: the watchdog signal (SIGABRT), then SIGCONT so a stopped
        // process gets it, and SIGKILL if it is not gone within TimeoutAbortSec.
        say("watchdog: robot %d silent for %.2f s (WatchdogSec=%gs): SIGABRT, as systemd does", r.id, since, o.watchdog_s);
        ::kill(r.pid, SIGABRT);
        ::kill(r.pid, SIGCONT);
        r.abort_at_s = now;
        r.cause = "the watchdog";
      }
      if (r.running && r.abort_at_s >= 0 && now - r.abort_at_s > kAbortTimeoutS) {
        ::kill(r.pid, SIGKILL);
        r.abort_at_s = now + 1e9;
      }
    }
    // Processes that ended: the stop helper, as the unit's ExecStopPost.
    for (Robot& r : robots) {
      if (r.running && ::waitpid(r.pid, &r.status, WNOHANG) == r.pid) {
        r.running = false;
        r.ended_s = now;
        r.speed_at_end = base_speed(r);
        say("robot %d ended (%s), its base at %.2f m/s", r.id, describe_status(r.status).c_str(), r.speed_at_end);
        if (o.stop_helper) {
          r.helper = spawn_logged({exe, "--stop-base", "--config", r.config}, r.dir + "/stop-base.txt", {});
          r.helper_s = now;
          if (r.helper <= 0) say("robot %d: cannot start the stop helper", r.id);
        }
        if (r.speed_at_end <= kStoppedSpeed) r.stopped_s = now;
      }
      if (!r.running && r.stopped_s < 0 && base_speed(r) <= kStoppedSpeed) {
        r.stopped_s = now;
        if (r.helper_s >= 0) say("robot %d: base stopped %.3f s after the stop helper started", r.id, now - r.helper_s);
      }
      if (r.helper > 0 && ::waitpid(r.helper, &r.helper_status, WNOHANG) == r.helper) r.helper = -1;
    }
    if (now >= next_progress_s && !o.quiet) {
      next_progress_s += o.progress_s;
      std::string line;
      char b[160];
      for (const Robot& r : robots) {
        const Vec2 p = true_position(r);
        std::snprintf(b, sizeof b, "%sr%d %s (%.1f, %.1f) %.1f m", line.empty() ? "" : " | ", r.id,
                      r.running ? "up" : "down", p.x, p.y, r.distance_m);
        line += b;
      }
      say("%s", line.c_str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (sock >= 0) ::close(sock);
  for (Robot& r : robots)
    if (r.notify_fd >= 0) ::close(r.notify_fd);
  const double wall_s = elapsed_since(t0);

  // The outputs: per robot what it wrote, and the trajectories on the map.
  int result = timed_out ? tools::kExitBadInput : tools::kExitOk;
  if (g_signal.load() != 0) result = 128 + g_signal.load();  // 130 (SIGINT), 143 (SIGTERM), as commap-sim
  const estimation::CommMap* shown = nullptr;
  std::unique_ptr<estimation::CommMap> leader_map;
  int shown_leader = -1;
  if (!o.quiet) std::printf("commap-sitl: %.1f s wall\n", wall_s);
  for (Robot& r : robots) {
    r.pty.reset();  // the pty goes, and its link with it
    const std::string id = std::to_string(r.id);
    const std::string report = slurp(r.dir + "/report-" + id + ".txt");
    const bool clean = WIFEXITED(r.status) && WEXITSTATUS(r.status) == 0;
    const bool termed_as_asked = r.termed_starting && WIFSIGNALED(r.status) && WTERMSIG(r.status) == SIGTERM;
    if (termed_as_asked) {
      std::fprintf(stderr, "commap-sitl: robot %d was still starting (not READY) at SIG%s: the SIGTERM passed on ended it before it wrote anything\n",
                   r.id, ::sigabbrev_np(g_signal.load()));
    } else if (!clean && !r.fault) {
      std::fprintf(stderr, "commap-sitl: robot %d ended with %s; its log (%s):\n%s\n", r.id, describe_status(r.status).c_str(),
                   r.log.c_str(), slurp(r.log).c_str());
      result = tools::kExitBadInput;
    }
    const std::string map_path = r.dir + "/map-" + id + ".cmap";
    if (shown == nullptr && std::filesystem::exists(map_path)) {
      leader_map = estimation::CommMap::create(estimation::ModelConfig{});
      estimation::MapMeta meta;
      if (const Status s = estimation::load_map_file(map_path, *leader_map, meta); s) {
        shown = leader_map.get();
        shown_leader = r.id;
      } else {
        std::fprintf(stderr, "commap-sitl: %s\n", s.error().message.c_str());
        result = tools::kExitBadInput;
      }
    }
    if (!o.quiet) {
      std::printf("  robot %d: %s, mode %s, %.1f m driven, %zu readings, %zu censored%s", r.id, describe_status(r.status).c_str(),
                  report_mode(report).c_str(), r.distance_m, csv_rows(r.dir + "/readings-" + id + ".csv"),
                  csv_rows(r.dir + "/censored-" + id + ".csv"), std::filesystem::exists(map_path) ? ", map" : "");
      if (r.stopped_s >= 0 && r.helper_s >= 0 && r.speed_at_end > kStoppedSpeed) {
        std::printf("; base stopped %.3f s after the stop helper started", r.stopped_s - r.helper_s);
      } else if (r.stopped_s < 0) {
        std::printf("; base STILL DRIVING at %.2f m/s", base_speed(r));
      }
      std::printf("\n");
    }
  }
  // summary.csv: one row per robot, for scripts and tests (the same figures as the lines above).
  std::string csv = "robot,end,fault,mode,distance_m,readings,censored,map,speed_at_end_m_s,stop_after_helper_s,pose_lost\n";
  for (const Robot& r : robots) {
    const std::string id = std::to_string(r.id);
    const std::string report = slurp(r.dir + "/report-" + id + ".txt");
    char row[400];
    const double stop_after = r.stopped_s >= 0 && r.helper_s >= 0 ? std::max(0.0, r.stopped_s - r.helper_s) : -1.0;
    const auto lost_at = report.find("pose: lost ");
    const long lost = lost_at == std::string::npos ? -1 : std::strtol(report.c_str() + lost_at + 11, nullptr, 10);
    std::snprintf(row, sizeof row, "%d,%s,%d,%s,%.3f,%zu,%zu,%d,%.3f,%.3f,%ld\n", r.id, describe_status(r.status).c_str(),
                  r.fault ? 1 : 0, report_mode(report).c_str(), r.distance_m, csv_rows(r.dir + "/readings-" + id + ".csv"),
                  csv_rows(r.dir + "/censored-" + id + ".csv"),
                  std::filesystem::exists(r.dir + "/map-" + id + ".cmap") ? 1 : 0, r.speed_at_end, stop_after, lost);
    csv += row;
  }
  if (const Status st = write_text(o.out_dir + "/summary.csv", csv); !st) {
    std::fprintf(stderr, "commap-sitl: %s\n", st.error().message.c_str());
    result = tools::kExitBadInput;
  }
  std::vector<std::vector<Vec2>> trajectories;
  for (const Robot& r : robots) trajectories.push_back(r.trajectory);
  const std::string png = o.out_dir + "/trajectories.png";
  const Status st = shown != nullptr
                        ? sim::write_map_png(png, *world, *shown, {robots[static_cast<std::size_t>(shown_leader)].start.x,
                                                                    robots[static_cast<std::size_t>(shown_leader)].start.y},
                                             trajectories)
                        : sim::write_trajectories_png(png, *world, trajectories);
  if (!st) {
    std::fprintf(stderr, "commap-sitl: %s\n", st.error().message.c_str());
    result = tools::kExitBadInput;
  } else if (!o.quiet) {
    std::printf("commap-sitl: %s: the true trajectories%s\n", png.c_str(),
                shown != nullptr ? (" on robot " + std::to_string(shown_leader) + "'s map").c_str() : " on the map");
  }
  return result;
}

}  // namespace commap::sitl
