// commap-experiment run: the lines of jobs.txt whose mission has no summary.json yet, through
// GNU parallel (--joblog appended, one log file per mission), with progress and an ETA from
// the joblog; failed missions are listed with the end of their log, and the others go on.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "common/file_io.hpp"
#include "tools/commap-experiment/experiment.hpp"
#include "tools/lib/cli.hpp"

namespace commap::experiment {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxJobsFileBytes = 64u << 20;

// SIGINT or SIGTERM sent to this process (kill, a supervisor, a terminal's Ctrl-C): passed on to
// parallel, on which it stops its missions and ends; then this process says what finished and
// exits 128 + the signal.
volatile sig_atomic_t g_stop_signal = 0;
volatile pid_t g_parallel = 0;
extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal == 0) g_stop_signal = sig;
  if (g_parallel > 0) ::kill(g_parallel, sig);
}

struct Line {
  std::size_t number = 0;  // in jobs.txt, from 1
  std::string command;
  std::string out;  // the mission's --out folder
};

bool in_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream ss(path);
  std::string d;
  while (std::getline(ss, d, ':'))
    if (!d.empty() && ::access((fs::path(d) / program).c_str(), X_OK) == 0) return true;
  return false;
}

struct JoblogEntry {
  double runtime_s = 0;
  int exitval = 0, signal = 0;
  std::string command;
};

// The joblog's entries after its first `skip` lines (header lines excluded).
std::vector<JoblogEntry> read_joblog(const std::string& path, std::size_t skip, std::size_t* lines_seen = nullptr) {
  std::vector<JoblogEntry> out;
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    if (n++ < skip) continue;
    if (line.rfind("Seq\t", 0) == 0) continue;
    // Seq Host Starttime JobRuntime Send Receive Exitval Signal Command
    std::vector<std::string> f;
    std::size_t pos = 0;
    for (int i = 0; i < 8; ++i) {
      const std::size_t tab = line.find('\t', pos);
      if (tab == std::string::npos) break;
      f.push_back(line.substr(pos, tab - pos));
      pos = tab + 1;
    }
    if (f.size() < 8) continue;  // a line being written
    JoblogEntry e;
    std::string rt = f[3];
    rt.erase(0, rt.find_first_not_of(" "));
    e.runtime_s = tools::parse_decimal(rt).value_or(0.0);
    e.exitval = static_cast<int>(tools::parse_decimal(f[6]).value_or(-1));
    e.signal = static_cast<int>(tools::parse_decimal(f[7]).value_or(0));
    e.command = line.substr(pos);
    out.push_back(e);
  }
  if (lines_seen) *lines_seen = n;
  return out;
}

std::string hms(double s) {
  if (!(s >= 0)) s = 0;
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  return buf;
}

std::string tail_of(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  std::string l;
  while (std::getline(in, l)) all.push_back(l);
  std::string s;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) s += "      " + all[i] + "\n";
  return s;
}

}  // namespace

int run_run(const std::string& jobs_path, int jobs, const std::string& joblog_arg, bool quiet) {
  const char* me = "commap-experiment run";
  // parallel appends its log to --joblog: onto the job file or plan.tsv it would garble them.
  // The files beside the job file (plan's plan.tsv, the joblog, the pending jobs) are beside the
  // file a symbolic link names, as plan writes them.
  fs::path base = fs::path(sibling_anchor(jobs_path)).parent_path();
  if (base.empty()) base = ".";
  const fs::path plan_tsv = base / kPlanFile;
  if (const auto in = joblog_arg.empty() ? std::nullopt : tools::overwritten_input(joblog_arg, {jobs_path, plan_tsv.string()})) {
    std::fprintf(stderr, "%s: --joblog %s: is %s; parallel would append its log to it\n", me, joblog_arg.c_str(), in->c_str());
    return tools::kExitBadInput;
  }
  auto bytes = read_file(jobs_path, kMaxJobsFileBytes);
  if (!bytes) {
    std::fprintf(stderr, "%s: %s\n", me, bytes.error().message.c_str());
    return tools::kExitBadInput;
  }
  std::vector<Line> lines;
  {
    std::string text(bytes.value().begin(), bytes.value().end());
    std::stringstream ss(text);
    std::string l;
    std::size_t n = 0;
    while (std::getline(ss, l)) {
      ++n;
      if (l.empty()) {
        std::fprintf(stderr, "%s: %s:%zu: empty line (a job file has one command per line, as plan writes it)\n", me, jobs_path.c_str(), n);
        return tools::kExitBadInput;
      }
      const std::vector<std::string> words = split_command(l);
      std::string out;
      for (std::size_t i = 0; i + 1 < words.size(); ++i)
        if (words[i] == "--out") out = words[i + 1];
      if (out.empty()) {
        std::fprintf(stderr, "%s: %s:%zu: no --out folder in the command (write job files with commap-experiment plan)\n", me,
                     jobs_path.c_str(), n);
        return tools::kExitBadInput;
      }
      lines.push_back({n, l, out});
    }
  }
  if (lines.empty()) {
    std::fprintf(stderr, "%s: %s: no jobs in the file\n", me, jobs_path.c_str());
    return tools::kExitBadInput;
  }
  std::vector<const Line*> pending;
  for (const Line& l : lines)
    if (!fs::exists(fs::path(l.out) / "summary.json")) pending.push_back(&l);
  const std::size_t skipped = lines.size() - pending.size();
  if (pending.empty()) {
    std::printf("run: all %zu missions of %s are done (each has its summary.json); nothing to run\n", lines.size(), jobs_path.c_str());
    return tools::kExitOk;
  }
  if (!in_path("parallel")) {
    std::fprintf(stderr, "%s: GNU parallel is not on PATH (Debian package parallel; make deps installs it)\n", me);
    return tools::kExitBadInput;
  }
  const std::string joblog = joblog_arg.empty() ? (base / kJoblogFile).string() : joblog_arg;
  // Each mission's output goes to <its --out>.log: the joblog says which failed, the log why.
  std::string input;
  std::error_code ec;
  for (const Line* l : pending) {
    fs::create_directories(fs::path(l->out).parent_path(), ec);
    input += l->command + " > " + shell_quote(l->out + ".log") + " 2>&1\n";
  }
  const std::string input_path = (base / ".pending-jobs.txt").string();
  if (Status s = write_file_atomic(input_path, {reinterpret_cast<const std::uint8_t*>(input.data()), input.size()}); !s) {
    std::fprintf(stderr, "%s: %s\n", me, s.error().message.c_str());
    return tools::kExitBadInput;
  }
  std::size_t joblog_lines = 0;
  read_joblog(joblog, 0, &joblog_lines);

  std::printf("run: %zu missions in %s: %zu done already (summary.json), running %zu, %d at once, through GNU parallel\n",
              lines.size(), jobs_path.c_str(), skipped, pending.size(), jobs);
  std::printf("  joblog %s (appended), each mission's output in <its folder>.log\n", joblog.c_str());
  std::fflush(stdout);

  const std::string jobs_arg = std::to_string(jobs);
  const std::string joblog_plus = "+" + joblog;  // + appends: earlier runs stay in the log
  std::vector<const char*> argv = {"parallel", "--will-cite", "--jobs", jobs_arg.c_str(), "--joblog", joblog_plus.c_str(),
                                   "--halt", "never", "-a", input_path.c_str(), nullptr};
  // Ctrl-C reaches parallel (the same process group), which stops its jobs; a signal sent to
  // this process alone is passed on to it (on_stop_signal). Before, SIGINT to this process was
  // ignored (the missions ran on) and SIGTERM ended it with parallel and its missions running
  // on as orphans. This process waits for parallel and then says what finished.
  // A SIGINT ignored at the start (a script's background job) stays ignored, as before.
  struct sigaction stop {}, old_int {}, old_term {};
  stop.sa_handler = on_stop_signal;
  sigemptyset(&stop.sa_mask);
  ::sigaction(SIGINT, nullptr, &old_int);
  if (old_int.sa_handler != SIG_IGN) ::sigaction(SIGINT, &stop, nullptr);
  ::sigaction(SIGTERM, &stop, &old_term);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGTERM, &old_term, nullptr);
    std::fprintf(stderr, "%s: cannot start parallel: %s\n", me, errno_text(errno).c_str());
    return tools::kExitBadInput;
  }
  if (pid == 0) {
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGTERM, &old_term, nullptr);
    ::execvp("parallel", const_cast<char* const*>(argv.data()));
    std::fprintf(stderr, "%s: cannot run parallel: %s\n", me, errno_text(errno).c_str());
    ::_exit(127);
  }
  g_parallel = pid;
  if (g_stop_signal != 0) ::kill(pid, g_stop_signal);  // a signal before parallel's pid was known
  int status = 0;
  std::size_t shown = 0;
  auto last_line = start;
  for (bool finished = false; !finished;) {
    // The joblog is read once more after parallel ends, so the last mission's line is shown.
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    finished = w == pid || (w < 0 && errno != EINTR);
    if (!finished) ::usleep(500 * 1000);
    const auto now = std::chrono::steady_clock::now();
    const std::vector<JoblogEntry> done = read_joblog(joblog, joblog_lines);
    // A line when a mission ends, and one a minute while none does.
    if (quiet || (done.size() == shown && now - last_line < std::chrono::seconds(60))) continue;
    shown = done.size();
    last_line = now;
    std::size_t failed = 0, ok = 0;
    double ok_runtime = 0;
    for (const auto& e : done) {
      const bool bad = e.exitval != 0 || e.signal != 0;
      failed += bad;
      if (!bad) ++ok, ok_runtime += e.runtime_s;
    }
    const double elapsed = std::chrono::duration<double>(now - start).count();
    // From the missions that finished (a failure at start-up, such as an unknown strategy, ends
    // in a moment and says nothing about how long the rest take), `jobs` at a time.
    std::string eta = "ETA after the first mission";
    if (ok > 0)
      eta = "ETA " + hms(ok_runtime / static_cast<double>(ok) * static_cast<double>(pending.size() - done.size()) / jobs);
    std::printf("run: %zu/%zu done, %zu failed, %s elapsed, %s\n", done.size(), pending.size(), failed, hms(elapsed).c_str(), eta.c_str());
    std::fflush(stdout);
  }
  g_parallel = 0;
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::vector<JoblogEntry> done = read_joblog(joblog, joblog_lines);
  std::size_t failed = 0, usage = 0;
  double runtime = 0;
  for (const auto& e : done) {
    runtime += e.runtime_s;
    if (e.exitval == 0 && e.signal == 0) continue;
    ++failed;
    if (e.exitval == tools::kExitUsage && e.signal == 0) ++usage;
    std::string log;
    const auto gt = e.command.rfind(" > ");
    if (gt != std::string::npos) {
      const auto words = split_command(e.command.substr(gt + 3));
      if (!words.empty()) log = words[0];
    }
    std::printf("run: FAILED (exit %d%s) after %.1f s: %s\n", e.exitval, e.signal ? (", signal " + std::to_string(e.signal)).c_str() : "",
                e.runtime_s, e.command.substr(0, gt).c_str());
    if (!log.empty()) std::printf("    %s ends:\n%s", log.c_str(), tail_of(log, 3).c_str());
  }
  const std::size_t not_run = pending.size() - std::min(pending.size(), done.size());
  std::printf("run: %zu ran (%zu ok, %zu failed), %zu skipped as done, %zu not run; wall time %s (%.1f s), %.1f s per mission\n",
              done.size(), done.size() - failed, failed, skipped, not_run, hms(wall).c_str(), wall,
              done.empty() ? 0.0 : runtime / static_cast<double>(done.size()));
  std::error_code rm;
  fs::remove(input_path, rm);
  if (g_stop_signal != 0) {
    std::printf("run: interrupted (%s): parallel and its missions were stopped, %zu missions did not finish; run the "
                "same command again to go on\n",
                g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM", failed + not_run);
    std::fflush(stdout);
    return 128 + g_stop_signal;
  }
  if (WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) == 127 && done.empty())) {
    std::fprintf(stderr, "%s: parallel ended abnormally\n", me);
    return tools::kExitBadInput;
  }
  if (failed > 0 || not_run > 0) {
    std::printf("run: %zu mission%s did not finish; run the same command again to retry only those\n", failed + not_run,
                tools::plural(static_cast<long long>(failed + not_run)));
    // Bad usage fails again on every retry: the grid (or the job file) has to change.
    if (usage > 0)
      std::printf("run: %zu of them exited 2 (commap-sim refused its command line: see its log above), which a retry "
                  "repeats: fix the grid and plan it again\n",
                  usage);
    return tools::kExitBadInput;
  }
  return tools::kExitOk;
}

}  // namespace commap::experiment
