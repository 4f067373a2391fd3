// The robot binary alone, as a user meets it: the exit codes (0 ok, 1 bad config or setup, 2 bad
// usage), the setups it refuses at start with the key named (a serial device that does not
// exist, an output that is not a writable folder, a start outside the free space), waiting for a
// serial device when told to (and the log's serial lost / up lines), SIGTERM with the systemd
// notifications (READY, watchdog pings, STOPPING), and `commap --stop-base` zeroing a base a
// dead process left driving.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <sys/un.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pty.hpp"
#include "hal/kobuki/commands.hpp"
#include "planning/environments.hpp"
#include "planning/free_space.hpp"
#include "tests/support/sanitizers.hpp"
#include "tests/tools/robot_harness.hpp"
#include "tests/tools/run_tool.hpp"

namespace commap {
namespace {

using Clock = std::chrono::steady_clock;

bool built() { return std::filesystem::exists(test::tool_path("commap")); }

// One robot's files in a scratch folder: a PM leader whose follower never comes.
struct OneRobot {
  explicit OneRobot(const std::string& tag) : dir(tag) {
    test::spit(dir("team.key"), test::kTestTeamKey);
    r.start = {1.5, 1.5};
    r.radio_port = test::free_udp_port();
    r.peer_port = test::free_udp_port();
    r.feed_port = test::free_udp_port();
    r.serial = dir("kobuki-0");
    r.output = dir("out-0");
    r.config = dir("robot-0.toml");
  }
  void write() const { test::spit(r.config, test::config_text(r)); }
  test::ToolRun run() const {
    write();
    return test::run_tool("commap", "--config '" + r.config + "'");
  }
  test::ScratchDir dir;
  test::RobotSetup r;
};

// The base behind a pty, stepped in real time while `until` says go on (at most `limit_s`).
template <typename Until>
void drive_pty(hal::fake::KobukiEmulator& emu, hal::fake::KobukiEmulatorPty& pty, double limit_s, Until until) {
  const auto t0 = Clock::now();
  double stepped_s = 0.0;
  for (;;) {
    const double now = std::chrono::duration<double>(Clock::now() - t0).count();
    if (now > limit_s || !until(now)) return;
    while (stepped_s + 0.010 <= now) {
      emu.step(10 * hal::kNanosPerMilli);
      stepped_s += 0.010;
    }
    pty.pump();
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
}

TEST(CommapRobot, ExitCodesFollowTheConvention) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  EXPECT_EQ(test::run_tool("commap", "--help").status, 0);
  const test::ToolRun none = test::run_tool("commap", "");
  EXPECT_EQ(none.status, 2) << none.out;
  EXPECT_NE(none.out.find("--config"), std::string::npos) << none.out;
  EXPECT_EQ(test::run_tool("commap", "--bogus").status, 2);
  EXPECT_EQ(test::run_tool("commap", "--config").status, 2);
  EXPECT_EQ(test::run_tool("commap", "--serial /dev/null --config x.toml").status, 2);
  EXPECT_EQ(test::run_tool("commap", "--stop-base").status, 2);
  const test::ToolRun missing = test::run_tool("commap", "--config /nonexistent/robot.toml");
  EXPECT_EQ(missing.status, 1) << missing.out;
  EXPECT_NE(missing.out.find("/nonexistent/robot.toml"), std::string::npos) << missing.out;
  // A bad config is 1 (it was 78), with the key named.
  test::ScratchDir dir("exit-codes");
  test::spit(dir("bad.toml"), "[robot]\nid = 0\nmap = \"office\"\nteam_key = \"k\"\n");
  const test::ToolRun bad = test::run_tool("commap", "--config '" + dir("bad.toml") + "'");
  EXPECT_EQ(bad.status, 1) << bad.out;
  EXPECT_NE(bad.out.find("missing required keys: mission.start, team.members"), std::string::npos) << bad.out;
}

TEST(CommapRobot, ASerialDeviceThatDoesNotExistIsRefused) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  OneRobot o("no-serial");
  const test::ToolRun run = o.run();  // no pty made: robot.serial names nothing
  EXPECT_EQ(run.status, 1) << run.out;
  EXPECT_NE(run.out.find("robot.serial: " + o.r.serial + ": No such file or directory"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("wait_for_serial"), std::string::npos) << run.out;
  EXPECT_FALSE(std::filesystem::exists(o.r.output + "/report-0.txt"));
}

TEST(CommapRobot, ASerialDeviceThatIsNotASerialPortIsRefused) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  OneRobot o("not-a-tty");
  test::spit(o.r.serial, "not a device\n");
  const test::ToolRun run = o.run();
  EXPECT_EQ(run.status, 1) << run.out;
  EXPECT_NE(run.out.find("robot.serial: " + o.r.serial + ": not a serial port"), std::string::npos) << run.out;
}

TEST(CommapRobot, AnOutputThatIsNotAWritableFolderIsRefused) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  OneRobot o("bad-output");
  hal::fake::KobukiEmulator emu;
  hal::fake::KobukiEmulatorPty pty(emu, o.r.serial.c_str());
  if (std::string(pty.error()) != "") GTEST_SKIP() << "cannot open a pty: " << pty.error();
  // A regular file: the final map would have been lost at the end.
  test::spit(o.r.output, "a file\n");
  test::ToolRun run = o.run();
  EXPECT_EQ(run.status, 1) << run.out;
  EXPECT_NE(run.out.find("robot.output: " + o.r.output + ": not a folder"), std::string::npos) << run.out;
  // Under a file: cannot be created.
  o.r.output = o.r.output + "/sub";
  run = o.run();
  EXPECT_EQ(run.status, 1) << run.out;
  EXPECT_NE(run.out.find("robot.output: " + o.r.output + ": cannot create the folder"), std::string::npos) << run.out;
  // A read-only folder (root may write anywhere, so only for other users).
  if (::geteuid() != 0) {
    o.r.output = o.dir("readonly");
    std::filesystem::create_directories(o.r.output);
    std::filesystem::permissions(o.r.output, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    run = o.run();
    EXPECT_EQ(run.status, 1) << run.out;
    EXPECT_NE(run.out.find("robot.output: " + o.r.output + ": cannot write in the folder"), std::string::npos) << run.out;
    std::filesystem::permissions(o.r.output, std::filesystem::perms::owner_all);
  }
}

// The files written at the end (readings-ID.csv, censored-ID.csv, report-ID.txt, map-ID.cmap)
// replaced a config or team key that sat in robot.output under one of those names: the mission
// ran, exit 0, and the config was gone. Refused at start, naming both, the file left whole.
TEST(CommapRobot, AnOutputThatWouldOverwriteTheConfigOrTheTeamKeyIsRefused) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  OneRobot o("output-is-input");
  hal::fake::KobukiEmulator emu;
  hal::fake::KobukiEmulatorPty pty(emu, o.r.serial.c_str());
  if (std::string(pty.error()) != "") GTEST_SKIP() << "cannot open a pty: " << pty.error();
  std::filesystem::create_directories(o.r.output);
  test::spit(o.r.output + "/team.key", test::kTestTeamKey);  // robot.team_key is relative to the config
  o.r.config = o.r.output + "/report-0.txt";
  o.write();
  const std::string config = test::slurp(o.r.config);
  test::ToolRun run = test::run_tool("commap", "--config '" + o.r.config + "'");
  EXPECT_EQ(run.status, 1) << run.out;
  EXPECT_NE(run.out.find("robot.output: " + o.r.output + ": its report-0.txt is the config " + o.r.config), std::string::npos)
      << run.out;
  EXPECT_EQ(test::slurp(o.r.config), config);
  // The team key, given on the command line, under the name of the censored readings.
  o.r.config = o.dir("robot-0.toml");
  o.write();
  test::spit(o.r.output + "/censored-0.csv", test::kTestTeamKey);
  run = test::run_tool("commap", "--config '" + o.r.config + "' --team-key '" + o.r.output + "/./censored-0.csv'");
  EXPECT_EQ(run.status, 1) << run.out;
  EXPECT_NE(run.out.find("its censored-0.csv is --team-key"), std::string::npos) << run.out;
  EXPECT_EQ(test::slurp(o.r.output + "/censored-0.csv"), test::kTestTeamKey);
}

TEST(CommapRobot, AStartOutsideTheFreeSpaceIsRefused) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  auto env = planning::load_environment("office");
  ASSERT_TRUE(env.ok()) << env.error().message;
  const planning::OccupancyGrid& g = env.value().grid;
  const planning::FreeSpace fs(g);
  // A wall cell, and a free cell that the robot's footprint does not fit in (next to a wall).
  std::optional<Vec2> wall, tight;
  for (int row = 1; row + 1 < g.height() && (!wall || !tight); ++row)
    for (int col = 1; col + 1 < g.width(); ++col) {
      const planning::CellIndex c{col, row};
      if (!wall && g.at(c) == planning::Cell::kOccupied && g.is_free({col + 1, row})) wall = g.centre_of(c);
      if (!tight && g.is_free(c) && !fs.is_free(c)) tight = g.centre_of(c);
    }
  ASSERT_TRUE(wall && tight);
  OneRobot o("bad-start");
  hal::fake::KobukiEmulator emu;
  hal::fake::KobukiEmulatorPty pty(emu, o.r.serial.c_str());
  if (std::string(pty.error()) != "") GTEST_SKIP() << "cannot open a pty: " << pty.error();
  struct Case {
    Vec2 start;
    const char* says;
  };
  for (const Case& c : {Case{{-40.0, 5.0}, "is outside the map"}, Case{*wall, "is inside a wall"},
                        Case{*tight, "is closer to a wall than the robot's radius"}}) {
    o.r.start = c.start;
    const test::ToolRun run = o.run();
    EXPECT_EQ(run.status, 1) << c.says << ": " << run.out;
    EXPECT_NE(run.out.find("mission.start: ("), std::string::npos) << run.out;
    EXPECT_NE(run.out.find(c.says), std::string::npos) << run.out;
  }
}

// robot.wait_for_serial: it starts without its base and says so; the device appears, goes and
// comes back, and the log says each once; SIGTERM ends it cleanly.
TEST(CommapRobot, WaitsForASerialDeviceAndLogsItsLossAndReturn) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  OneRobot o("wait-serial");
  o.r.robot_extra = "wait_for_serial = true\n";
  o.write();
  const std::string log = o.dir("log.txt");
  const pid_t pid = test::spawn_commap({"--config", o.r.config}, log);
  ASSERT_GT(pid, 0);
  int status = 0;
  auto log_has = [&](const std::string& s) { return test::slurp(log).find(s) != std::string::npos; };
  const auto t0 = Clock::now();
  while (!log_has("waiting for it") && test::alive(pid, status) &&
         std::chrono::duration<double>(Clock::now() - t0).count() < 60.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(log_has("waiting for it")) << test::slurp(log);
  {
    hal::fake::KobukiEmulator emu;
    hal::fake::KobukiEmulatorPty pty(emu, o.r.serial.c_str());
    ASSERT_EQ(std::string(pty.error()), "");
    drive_pty(emu, pty, 10.0, [&](double) { return !log_has("serial port up"); });
    EXPECT_TRUE(log_has("serial port up: " + o.r.serial)) << test::slurp(log);
    pty.unplug();
    drive_pty(emu, pty, 10.0, [&](double) { return !log_has("serial port lost"); });
    EXPECT_TRUE(log_has("serial port lost")) << test::slurp(log);
    ASSERT_TRUE(pty.replug());
    drive_pty(emu, pty, 10.0, [&](double) {
      const std::string t = test::slurp(log);
      return t.find("serial port up") == t.rfind("serial port up");  // until a second one
    });
    ::kill(pid, SIGTERM);
    drive_pty(emu, pty, 30.0, [&](double) { return test::alive(pid, status); });
  }
  if (test::alive(pid, status)) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  const std::string text = test::slurp(log);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << text;
  const auto count = [&](const std::string& s) {
    std::size_t n = 0;
    for (std::size_t at = text.find(s); at != std::string::npos; at = text.find(s, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("serial port up"), 2u) << text;
  EXPECT_EQ(count("serial port lost"), 1u) << text;
}

// SIGTERM stops a robot at once, mid-mission and before it heard its teammate: exit 0, the
// final report, the (empty) readings files, and no map for a leader without readings (nothing
// to fit). Under a notify socket it says READY, pings the watchdog and says STOPPING.
// commap as a user without real-time privileges (as root: a child that became nobody, its
// limits brought down), logging into `log`; runs `exe` (a copy that nobody can reach, see
// nobody_can_run) and returns its exit status, or -1.
int run_unprivileged(const std::string& exe, const std::string& config, const std::string& log, double timeout_s) {
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0 || ::dup2(fd, STDOUT_FILENO) < 0 || ::dup2(fd, STDERR_FILENO) < 0) ::_exit(120);
    const rlimit one_page{4096, 4096}, no_rt{0, 0};
    (void)::setrlimit(RLIMIT_MEMLOCK, &one_page);
    (void)::setrlimit(RLIMIT_RTPRIO, &no_rt);
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(121);
    ::execl(exe.c_str(), exe.c_str(), "--config", config.c_str(), static_cast<char*>(nullptr));
    ::_exit(122);
  }
  int status = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (test::alive(pid, status)) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A copy of build/commap and of the office map beside it (bin/commap, planning/envs) in `dir`,
// which the test opened to everyone, so that nobody can run it: a clone in a folder only root
// can enter (/root, or make fresh-check's mktemp -d folder) hides build/commap from nobody,
// whose exec then fails (found by make fresh-check: exit 122). Returns the copy's path.
std::string nobody_can_run(const test::ScratchDir& dir) {
  namespace fs = std::filesystem;
  const fs::path build = test::tool_path("commap").parent_path();
  fs::create_directories(dir("bin"));
  fs::create_directories(dir("planning/envs"));
  for (const char* d : {"bin", "planning", "planning/envs"}) ::chmod(dir(d).c_str(), 0755);
  fs::copy_file(build / "commap", dir("bin/commap"), fs::copy_options::overwrite_existing);
  ::chmod(dir("bin/commap").c_str(), 0755);
  for (const char* f : {"office.yaml", "office.pgm"}) {
    fs::copy_file(build / ".." / "planning" / "envs" / f, dir(std::string("planning/envs/") + f),
                  fs::copy_options::overwrite_existing);
    ::chmod(dir(std::string("planning/envs/") + f).c_str(), 0644);
  }
  return dir("bin/commap");
}

// Real-time settings the system refuses (no CAP_IPC_LOCK, CAP_SYS_NICE or limits for them):
// logged with the reason, and the mission runs to its end, exit 0; with realtime.required the
// robot refuses to start, exit 1, naming the key.
TEST(CommapRobot, RealtimeSettingsTheSystemRefusesAreLoggedOrRefused) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  OneRobot o("realtime");
  o.r.minutes = 0.05;
  o.r.robot_extra = "wait_for_serial = true\n";  // no base: nobody could not open a pty of root's
  // The unprivileged robot reads its config and key, and writes its outputs, here.
  ::chmod(o.dir("").c_str(), 0777);
  const std::string exe = nobody_can_run(o.dir);
  const std::string rt = "\n[realtime]\nlock_memory = true\nfifo_priority = 20\n";
  test::spit(o.r.config, test::config_text(o.r) + rt);
  const std::string log = o.dir("log.txt");
  ASSERT_EQ(run_unprivileged(exe, o.r.config, log, 60.0), 0) << test::slurp(log);
  std::string text = test::slurp(log);
  // Under make asan the lock cannot be refused (tests/support/sanitizers.hpp).
  const std::string lock_refused = test::kMlockallIsIntercepted
                                       ? "commap: realtime.lock_memory: memory locked (mlockall)"
                                       : "commap: realtime.lock_memory: mlockall: ";
  EXPECT_NE(text.find(lock_refused), std::string::npos) << text;
  if (!test::kMlockallIsIntercepted) {
    EXPECT_NE(text.find("(needs CAP_IPC_LOCK"), std::string::npos) << text;
  }
  EXPECT_NE(text.find("commap: realtime.fifo_priority: SCHED_FIFO priority 20: Operation not permitted (needs "
                      "CAP_SYS_NICE"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("running without it (realtime.required = false)"), std::string::npos) << text;
  EXPECT_NE(text.find("stopped (mission over)"), std::string::npos) << text;
  test::spit(o.r.config, test::config_text(o.r) + rt + "required = true\n");
  EXPECT_EQ(run_unprivileged(exe, o.r.config, log, 60.0), 1) << test::slurp(log);
  text = test::slurp(log);
  EXPECT_NE(text.find(lock_refused), std::string::npos) << text;
  EXPECT_NE(text.find("(realtime.required = true)"), std::string::npos) << text;
  EXPECT_EQ(text.find("stopped ("), std::string::npos) << "its mission ran: " << text;
}

TEST(CommapRobot, SigtermStopsALeaderWithItsReportAndNotifiesSystemd) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  OneRobot o("sigterm");
  hal::fake::KobukiEmulator emu;
  hal::fake::KobukiEmulatorPty pty(emu, o.r.serial.c_str());
  if (std::string(pty.error()) != "") GTEST_SKIP() << "cannot open a pty: " << pty.error();
  o.write();
  // systemd's end of $NOTIFY_SOCKET, abstract.
  const std::string name = "commap-robot-test-" + std::to_string(::getpid());
  const int notify = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path + 1, name.data(), name.size());
  ASSERT_EQ(::bind(notify, reinterpret_cast<sockaddr*>(&a), static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size())), 0);
  const std::string log = o.dir("log-0.txt");
  const pid_t pid = test::spawn_commap({"--config", o.r.config}, log, {"NOTIFY_SOCKET=@" + name, "WATCHDOG_USEC=400000"});
  ASSERT_GT(pid, 0);
  std::vector<std::string> messages;
  double term_at_s = -1.0, termed_s = -1.0, last_s = 0.0;
  int status = 0;
  drive_pty(emu, pty, 60.0, [&](double now) {
    last_s = now;
    char buf[64];
    for (ssize_t n; (n = ::recv(notify, buf, sizeof buf, 0)) > 0;) messages.emplace_back(buf, static_cast<std::size_t>(n));
    // Once it runs, give it two seconds, then SIGTERM.
    if (term_at_s < 0 && !messages.empty() && messages.front() == "READY=1") term_at_s = now + 2.0;
    if (term_at_s >= 0 && now >= term_at_s && termed_s < 0) {
      ::kill(pid, SIGTERM);
      termed_s = now;
    }
    return test::alive(pid, status);
  });
  char buf[64];
  for (ssize_t n; (n = ::recv(notify, buf, sizeof buf, 0)) > 0;) messages.emplace_back(buf, static_cast<std::size_t>(n));
  ::close(notify);
  if (test::alive(pid, status)) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    FAIL() << "no exit after SIGTERM; log:\n" << test::slurp(log);
  }
  const std::string text = test::slurp(log);
  ASSERT_GE(termed_s, 0.0) << "it exited before SIGTERM; log:\n" << text;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status << "; log:\n" << text;
  EXPECT_LT(last_s - termed_s, 5.0) << "SIGTERM took " << last_s - termed_s << " s";
  EXPECT_NE(text.find("stopped (signal)"), std::string::npos) << text;
  const std::string report = test::slurp(o.r.output + "/report-0.txt");
  EXPECT_NE(report.find("robot 0 (leader, pm): mode stopped"), std::string::npos) << report;
  EXPECT_NE(text.find("no readings, so no final map"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(o.r.output + "/map-0.cmap"));
  EXPECT_EQ(test::slurp(o.r.output + "/readings-0.csv"), "x_src,y_src,x_dst,y_dst,rssi_dbm,walls,robot,seq\n");
  EXPECT_EQ(test::slurp(o.r.output + "/censored-0.csv"), "x_src,y_src,x_dst,y_dst,rssi_dbm,walls,robot,seq\n");
  // READY first, STOPPING last, and watchdog pings in between: 2 s at one per 100 ms at least.
  ASSERT_GE(messages.size(), 3u);
  EXPECT_EQ(messages.front(), "READY=1");
  EXPECT_EQ(messages.back(), "STOPPING=1");
  EXPECT_GE(std::count(messages.begin(), messages.end(), std::string("WATCHDOG=1")), 15) << messages.size();
}

// `commap --stop-base`: a base that a killed firmware left driving gets zero velocity over its
// pty within a second; an absent device is exit 1 naming it.
TEST(CommapRobot, StopBaseZeroesABaseLeftDriving) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  OneRobot o("stop-base");
  hal::fake::KobukiEmulator emu;
  hal::fake::KobukiEmulatorPty pty(emu, o.r.serial.c_str());
  if (std::string(pty.error()) != "") GTEST_SKIP() << "cannot open a pty: " << pty.error();
  o.write();
  emu.receive(hal::kobuki::encode(hal::kobuki::BaseControl{300, 0}).span());
  emu.step(100 * hal::kNanosPerMilli);
  ASSERT_GT(emu.left_speed_m_s(), 0.2);
  const std::string log = o.dir("stop.txt");
  const pid_t pid = test::spawn_commap({"--stop-base", "--config", o.r.config}, log);
  ASSERT_GT(pid, 0);
  int status = 0;
  double stopped_s = -1.0;
  drive_pty(emu, pty, 10.0, [&](double now) {
    if (stopped_s < 0 && emu.left_speed_m_s() == 0.0 && emu.right_speed_m_s() == 0.0) stopped_s = now;
    return test::alive(pid, status) || stopped_s < 0;
  });
  ASSERT_GE(stopped_s, 0.0) << test::slurp(log);
  EXPECT_LT(stopped_s, 1.0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << test::slurp(log);
  EXPECT_NE(test::slurp(log).find("stopped (zero velocity sent)"), std::string::npos) << test::slurp(log);
  std::printf("commap --stop-base: the base stopped %.3f s after the helper started\n", stopped_s);
  const test::ToolRun absent = test::run_tool("commap", "--stop-base --serial '" + o.dir("nothing") + "'");
  EXPECT_EQ(absent.status, 1) << absent.out;
  EXPECT_NE(absent.out.find(o.dir("nothing")), std::string::npos) << absent.out;
}

// Found by the careless-user review (round 5): `commap --config a.toml --config b.toml` ran b
// without a word (the first silently replaced); `--config=FILE`, as every other program takes
// options, was "unknown or incomplete argument"; and `--stop-base --config FILE --serial DEV`
// ignored the config's device without saying so.
TEST(CommapRobot, EachOptionOnceAndInEitherSpelling) {
  if (!built()) GTEST_SKIP() << "build/commap is not built";
  OneRobot o("options");
  o.write();
  // Past the arguments: the serial device (absent here) is what stops it, named.
  test::ToolRun r = test::run_tool("commap", "--config='" + o.r.config + "'");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("robot.serial: " + o.r.serial), std::string::npos) << r.out;
  r = test::run_tool("commap", "--config '" + o.r.config + "' --config '" + o.dir("other.toml") + "'");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap: --config given twice ('" + o.r.config + "', '" + o.dir("other.toml") + "'): give it once"),
            std::string::npos)
      << r.out;
  r = test::run_tool("commap", "--config ''");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap: --config: an empty file name"), std::string::npos) << r.out;
  r = test::run_tool("commap", "--stop-base --config '" + o.r.config + "' --serial '" + o.dir("nothing") + "'");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--stop-base takes --config FILE or --serial DEVICE, not both"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace commap
