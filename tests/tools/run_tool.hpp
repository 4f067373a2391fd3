// Running a built program from the tests of tests/tools/: the binaries are found next to the
// test binary's folder (<build>/tests/test_tools -> <build>/<name>), run through sh so a test
// can set limits (ulimit -f for a full disk), and give back their exit status and output.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace commap::test {

inline std::filesystem::path tool_path(const std::string& name) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return exe.parent_path().parent_path() / name;
}

struct ToolRun {
  int status = -1;  // the exit status; -1 when killed by a signal (a crash, an abort)
  std::string out;  // stdout and stderr
};

// `prefix` runs first in the same shell (e.g. "ulimit -f 8;").
inline ToolRun run_tool(const std::string& name, const std::string& args, const std::string& prefix = "") {
  ToolRun r;
  const std::string cmd = "sh -c '" + prefix + " exec \"$0\" \"$@\"' " + tool_path(name).string() + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// A full disk for the program: writes past `blocks` 512-byte blocks fail with EFBIG (SIGXFSZ,
// which would kill it, is ignored so the program sees the error as on a real full disk).
inline std::string full_disk(int blocks) { return "trap \"\" XFSZ; ulimit -f " + std::to_string(blocks) + ";"; }

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void spit(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// A scratch folder, removed at the end.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("commap-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string operator()(const std::string& name) const { return (path_ / name).string(); }
  // Names left in the folder, to see that no temporary file stayed behind.
  std::size_t entries() const {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(path_)) ++n;
    return n;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace commap::test
