// The bench with faults, as `make sitl SITL_ARGS="--kill 1@0.2 --sigstop 2@0.2"` runs it: three
// RAND robots over loopback multicast; robot 1 is killed with SIGKILL, robot 2 stopped with
// SIGSTOP mid-drive. The emulated bases have no timeout of their own, so both would drive on;
// the bench plays systemd: the watchdog aborts the hung process, and after each end the stop
// helper (the unit's ExecStopPost, `commap --stop-base`) zeroes the base within a second. Robot 0
// runs to the end and, solo, still writes its readings. Also: the bench's usage errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "tests/tools/robot_harness.hpp"
#include "tests/tools/run_tool.hpp"

namespace commap {
namespace {

bool built() {
  return std::filesystem::exists(test::tool_path("commap")) && std::filesystem::exists(test::tool_path("commap-sitl"));
}

TEST(CommapSitl, KilledAndHungRobotsHaveTheirBasesStopped) {
  if (!built()) GTEST_SKIP() << "build/commap or build/commap-sitl is not built";
  test::ScratchDir dir("sitl-faults");
  const test::SitlRun run = test::run_sitl("--robots 3 --strategy rand --minutes 0.4 --seed 3 --kill 1@0.2 "
                                           "--sigstop 2@0.2 --progress 5 --out '" + dir("sitl") + "'",
                                           dir(""), dir(""), 150.0);
  ASSERT_EQ(run.status, 0) << run.out;
  const std::string summary = test::slurp(dir("sitl/summary.csv"));
  const auto r0 = test::summary_row(summary, 0), r1 = test::summary_row(summary, 1), r2 = test::summary_row(summary, 2);
  ASSERT_EQ(r0.size(), 11u) << summary;
  ASSERT_EQ(r1.size(), 11u) << summary;
  ASSERT_EQ(r2.size(), 11u) << summary;
  SCOPED_TRACE(summary + "\n" + run.out);
  // Robot 0: the whole mission, its own readings written though it leads no one.
  EXPECT_EQ(r0[1], "exit 0");
  EXPECT_GT(std::stoul(r0[5]), 0u);
  EXPECT_EQ(r0[7], "0");  // RAND: no map
  // Robot 1: kill -9 while its base drove; the stop helper stopped it within a second.
  EXPECT_EQ(r1[1], "killed by KILL");
  EXPECT_EQ(r1[2], "1");
  EXPECT_GT(std::stod(r1[8]), 0.0) << "the base was not driving when the process died: the test shows nothing";
  EXPECT_GE(std::stod(r1[9]), 0.0);
  EXPECT_LT(std::stod(r1[9]), 1.0);
  // Robot 2: SIGSTOP; the watchdog (1 s) aborted it, then the stop helper stopped its base.
  EXPECT_NE(run.out.find("watchdog: robot 2 silent"), std::string::npos);
  EXPECT_EQ(r2[1], "killed by ABRT");
  EXPECT_GT(std::stod(r2[8]), 0.0) << "the base was not driving when the process died: the test shows nothing";
  EXPECT_GE(std::stod(r2[9]), 0.0);
  EXPECT_LT(std::stod(r2[9]), 1.0);
  EXPECT_TRUE(std::filesystem::exists(dir("sitl/trajectories.png")));
  EXPECT_NE(test::slurp(dir("sitl/robot-1/stop-base.txt")).find("zero velocity sent"), std::string::npos);
  std::printf("bench faults: kill -9: base stopped %s s after the stop helper started; SIGSTOP: aborted by the "
              "watchdog, base stopped %s s after the helper\n",
              r1[9].c_str(), r2[9].c_str());
}

// The bench run: a process stopped for 21 s while its base drove (no watchdog to end
// it), then continued. The base drove on blind; the robot now says its pose is lost, once, with
// the cause, stands, and takes no reading, instead of mapping from a pose metres from the truth.
TEST(CommapSitl, AProcessStoppedWhileDrivingComesBackWithItsPoseLost) {
  if (!built()) GTEST_SKIP() << "build/commap or build/commap-sitl is not built";
  test::ScratchDir dir("sitl-pose");
  const test::SitlRun run = test::run_sitl("--robots 2 --strategy rand --minutes 0.75 --seed 3 --watchdog 0 "
                                           "--sigstop 1@0.15 --sigcont 1@0.5 --progress 5 --out '" + dir("sitl") + "'",
                                           dir(""), dir(""), 180.0);
  ASSERT_EQ(run.status, 0) << run.out;
  SCOPED_TRACE(run.out);
  const auto at = run.out.find("fault: SIGSTOP robot 1 (its base at ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_GT(std::stod(run.out.substr(at + 36)), 0.0) << "the base stood when the process stopped: the test shows nothing";
  const std::string log = test::slurp(dir("sitl/robot-1/log.txt"));
  const auto lost = log.find("commap: pose lost (mission step driving): a feedback gap while the base drove");
  EXPECT_NE(lost, std::string::npos) << log;
  EXPECT_EQ(log.find("commap: pose lost", lost + 1), std::string::npos) << "said more than once: " << log;
  EXPECT_EQ(log.find("commap: pose back"), std::string::npos) << log;
  const std::string report = test::slurp(dir("sitl/robot-1/report-1.txt"));
  EXPECT_NE(report.find("mode pose lost (mission step "), std::string::npos) << report;
  EXPECT_NE(report.find("POSE LOST: a feedback gap"), std::string::npos) << report;
  EXPECT_NE(report.find("pose: lost 1, back 0"), std::string::npos) << report;
  EXPECT_NE(report.find("lost after a 2"), std::string::npos) << "the gap was 21 s: " << report;
  const auto r1 = test::summary_row(test::slurp(dir("sitl/summary.csv")), 1);
  ASSERT_EQ(r1.size(), 11u);
  EXPECT_EQ(r1[1], "exit 0");
  EXPECT_EQ(r1[10], "1");
}

// SIGTERM to the bench mid-mission: every robot is stopped cleanly (SIGTERM passed on), writes
// its report and readings, and the bench exits 143.
TEST(CommapSitl, SigtermStopsEveryRobotWithItsOutputs) {
  if (!built()) GTEST_SKIP() << "build/commap or build/commap-sitl is not built";
  test::ScratchDir dir("sitl-term");
  const std::string exe = test::tool_path("commap-sitl").string(), out = dir("sitl"), log = dir("sitl.txt");
  const std::vector<std::string> args = {exe, "--robots", "2", "--minutes", "5", "--progress", "5", "--out", out};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  ASSERT_EQ(::posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), ::environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  int status = 0;
  // Both robots up, then SIGTERM.
  while (test::alive(pid, status) && elapsed() < 60.0) {
    const std::string t = test::slurp(log);
    if (t.find("robot 0 ready") != std::string::npos && t.find("robot 1 ready") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, SIGTERM);
  const double termed = elapsed();
  while (test::alive(pid, status) && elapsed() < termed + 60.0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (test::alive(pid, status)) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    FAIL() << "the bench did not stop after SIGTERM:\n" << test::slurp(log);
  }
  const std::string text = test::slurp(log);
  ASSERT_TRUE(WIFEXITED(status)) << text;
  EXPECT_EQ(WEXITSTATUS(status), 143) << text;
  EXPECT_LT(elapsed() - termed, 20.0) << text;
  for (int i = 0; i < 2; ++i) {
    const std::string d = out + "/robot-" + std::to_string(i);
    EXPECT_NE(test::slurp(d + "/log.txt").find("stopped (signal)"), std::string::npos) << test::slurp(d + "/log.txt");
    EXPECT_TRUE(std::filesystem::exists(d + "/report-" + std::to_string(i) + ".txt"));
    EXPECT_TRUE(std::filesystem::exists(d + "/readings-" + std::to_string(i) + ".csv"));
  }
}

// Ctrl-C in the first moments, while the robots still load their maps (before their handlers):
// the SIGTERM passed on ends them by the signal, which is what was asked, not a robot failure;
// the bench exits 130 as after any Ctrl-C (it said 1 and "robot N ended with killed by TERM").
TEST(CommapSitl, SigintWhileTheRobotsStartIsAnInterruptionNotAFailure) {
  if (!built()) GTEST_SKIP() << "build/commap or build/commap-sitl is not built";
  test::ScratchDir dir("sitl-int");
  const std::string exe = test::tool_path("commap-sitl").string(), out = dir("sitl"), log = dir("sitl.txt");
  const std::vector<std::string> args = {exe, "--robots", "2", "--strategy", "rand", "--minutes", "0.5", "--quiet", "--out", out};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  ASSERT_EQ(::posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), ::environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  // Until the robots exist (their folders), then at once: they are still starting.
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  int status = 0;
  while (test::alive(pid, status) && elapsed() < 30.0 && !std::filesystem::exists(out + "/robot-1/log.txt"))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGINT);
  while (test::alive(pid, status) && elapsed() < 90.0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (test::alive(pid, status)) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    FAIL() << "the bench did not stop after SIGINT:\n" << test::slurp(log);
  }
  const std::string text = test::slurp(log);
  ASSERT_TRUE(WIFEXITED(status)) << text;
  EXPECT_EQ(WEXITSTATUS(status), 130) << text;
  EXPECT_EQ(text.find("ended with killed by TERM"), std::string::npos) << text;
}

TEST(CommapSitl, BadUsageIsRefusedBeforeAnythingRuns) {
  if (!built()) GTEST_SKIP() << "build/commap or build/commap-sitl is not built";
  test::ScratchDir dir("sitl-usage");
  const std::string out = " --out '" + dir("o") + "'";
  for (const std::string& args : {std::string("--robots 3 --strategy pm"), std::string("--robots 0"),
                                  std::string("--minutes nan"), std::string("--robots 2 --kill 2@0.1"),
                                  std::string("--minutes 1 --kill 0@2"), std::string("--watchdog 0.01"),
                                  std::string("--strategy graph"), std::string("--env nowhere"),
                                  std::string("--fifo-priority 100"), std::string("--fifo-priority -1")}) {
    const test::ToolRun r = test::run_tool("commap-sitl", args + out);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
  }
  // The fault flags name themselves and the half that is wrong (the message was "robot 2 at
  // minute 0.1: not a robot of the 2 or not within the 5-minute mission").
  for (const auto& [args, expect] : std::vector<std::pair<std::string, std::string>>{
           {"--robots 2 --kill 2@0.1", "commap-sitl: --kill 2@0.1: there is no robot 2 in a team of 2 (ids 0..1)"},
           {"--robots 2 --sigstop 5@0.1", "commap-sitl: --sigstop 5@0.1: there is no robot 5"},
           {"--robots 2 --minutes 1 --sigcont 0@2", "commap-sitl: --sigcont 0@2: minute 2 is outside the 1-minute mission"},
           {"--robots 2 --minutes 1 --forge 1@3", "commap-sitl: --forge 1@3: minute 3 is outside"}}) {
    const test::ToolRun r = test::run_tool("commap-sitl", args + out);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << args << "\n" << r.out;
  }
  const test::ToolRun no_binary = test::run_tool("commap-sitl", "--commap /nonexistent/commap" + out);
  EXPECT_EQ(no_binary.status, 1) << no_binary.out;
  EXPECT_NE(no_binary.out.find("/nonexistent/commap"), std::string::npos) << no_binary.out;
}

TEST(CommapSitl, ATinyMissionAndTheWorldsErrorsAreRefusedBeforeAnythingRuns) {
  // Issue 21: the bench shares commap-sim's --minutes bounds and SimWorld::load, whose Error
  // carries the exit code; it is printed after commap-sitl's name, as every other message of
  // the bench (it began "commap-sim:", the loader's program, not the one the user ran).
  if (!built()) GTEST_SKIP() << "build/commap or build/commap-sitl is not built";
  test::ScratchDir dir("sitl-world");
  const std::string out = " --quiet --out '" + dir("o") + "'";
  for (const auto& [args, status, expect] : std::vector<std::tuple<std::string, int, std::string>>{
           {"--minutes 1e-300", 2, "commap-sitl: --minutes: 1e-300 is outside [0.001, 600]\n"},
           {"--env atlantis", 2,
            "commap-sitl: --env: unknown environment 'atlantis': expected one of office, cluttered, willow, grass, or a map "
            "file ending in .yaml\n"},
           {"--env " + dir("missing.yaml"), 1,
            "commap-sitl: --env: map YAML: " + dir("missing.yaml") + ": cannot open: No such file or directory\n"},
           {"--signal path_loss=-2", 2,
            "commap-sitl: --signal path_loss=-2: signal.path_loss: must be a number > 0 and <= 20, got -2\n"}}) {
    const test::ToolRun r = test::run_tool("commap-sitl", args + out);
    EXPECT_EQ(r.status, status) << args << "\n" << r.out;
    EXPECT_EQ(r.out, expect) << args;
  }
  EXPECT_FALSE(std::filesystem::exists(dir("o")));
}

// Found by the careless-user review (round 5): the bench loads its world through commap-sim's
// code, whose messages began "commap-sim: " (`commap-sitl --signal-file DIR` said "commap-sim:
// --signal-file: DIR: is a directory"); and --fifo-priority 1.5 was CLI11's "Value 1.5 not in
// range 0 to 99", which contradicts the value given.
TEST(CommapSitl, WorldAndPriorityMessagesNameTheBench) {
  if (!built()) GTEST_SKIP() << "build/commap or build/commap-sitl is not built";
  test::ScratchDir dir("sitl-names");
  std::filesystem::create_directories(dir("folder"));
  const std::string out = " --out '" + dir("o") + "'";
  for (const auto& [args, status, expect] : std::vector<std::tuple<std::string, int, std::string>>{
           {"--env nowhere", 2, "commap-sitl: --env: unknown environment 'nowhere'"},
           {"--signal-file '" + dir("folder") + "'", 1, "commap-sitl: --signal-file: " + dir("folder") + ": is a directory"},
           {"--signal no_such_key=1", 2, "commap-sitl: --signal no_such_key=1: "},
           {"--fifo-priority 1.5", 2, "commap-sitl: --fifo-priority: must be a whole decimal number from 0 to 99, got '1.5'"}}) {
    const test::ToolRun r = test::run_tool("commap-sitl", args + out);
    EXPECT_EQ(r.status, status) << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind(expect, 0), 0u) << args << "\n" << r.out;
    EXPECT_EQ(r.out.find("commap-sim:"), std::string::npos) << args << "\n" << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir("o"))) << "a refused run made its --out";
  // A folder as the robot binary was "cannot start DIR", no reason given.
  const test::ToolRun folder = test::run_tool("commap-sitl", "--commap '" + dir("folder") + "'" + out);
  EXPECT_EQ(folder.status, 1) << folder.out;
  EXPECT_NE(folder.out.find("commap-sitl: " + dir("folder") + ": not an executable robot binary"), std::string::npos)
      << folder.out;
}

// Found by the careless-user review (round 5): --report-at 0 sent SIGUSR1 as the robots started,
// before they had installed its handler, and its default action ended every robot ("robot 0
// ended with killed by USR1", exit 1). A due report now waits until every robot is ready; with
// --watchdog 0 too, which used to give the robots no NOTIFY_SOCKET and so no READY to wait for.
TEST(CommapSitl, AReportAtMinuteZeroWaitsForTheRobotsToStart) {
  if (!built()) GTEST_SKIP() << "build/commap or build/commap-sitl is not built";
  test::ScratchDir dir("sitl-report0");
  const test::ToolRun r = test::run_tool(
      "commap-sitl", "--robots 2 --strategy rand --minutes 0.1 --seed 3 --report-at 0 --watchdog 0 --out '" + dir("o") + "'");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("killed by USR1"), std::string::npos) << r.out;
  const auto ready = r.out.find("robot 1 ready"), report = r.out.find("SIGUSR1 to every robot");
  ASSERT_NE(report, std::string::npos) << r.out;
  EXPECT_LT(std::max(r.out.find("robot 0 ready"), ready), report) << r.out;
  for (const char* id : {"0", "1"})
    EXPECT_TRUE(std::filesystem::exists(dir("o") + "/robot-" + id + "/report-" + id + ".txt")) << id;
}

}  // namespace
}  // namespace commap
