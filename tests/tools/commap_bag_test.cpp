// ros/commap_ros/scripts/commap-bag (run as /usr/bin/python3 with the repository's ros folder and
// the built programs): where its outputs go and which inputs it refuses before reading them.
// An existing FIFO or device named by -o is written in place, never replaced by a regular file
// (as common/file_io's AtomicFile does; run as root, the old rename turned /dev/full into a
// regular file); a directory, a missing folder, an endless device as input fail with exit 1
// naming the path, never a hang. Skipped with a message without python3's rosbag or the
// generated messages (make ros).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/tools/run_tool.hpp"

namespace {

using namespace commap;
namespace fs = std::filesystem;

constexpr const char* kPython = "/usr/bin/python3";

fs::path build_dir() { return test::tool_path("commap-map").parent_path(); }
fs::path repo() { return build_dir().parent_path(); }
fs::path script() { return repo() / "ros/commap_ros/scripts/commap-bag"; }

// `before` runs first in the same shell (e.g. a reader started in the background); every run is
// bounded by timeout(1), so a regression that hangs fails instead of stopping the tests.
test::ToolRun sh(const std::string& before, const std::string& args) {
  const std::string cmd = "sh -c '" + before + " ROS_PACKAGE_PATH=" + (repo() / "ros").string() + " COMMAP_BUILD=" +
                          build_dir().string() + " timeout 60 " + kPython + " " + script().string() + " " + args +
                          "; r=$?; wait; exit $r' 2>&1";
  test::ToolRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

bool ready() {
  return fs::exists(kPython) && fs::exists(script()) && fs::exists(build_dir() / "ros/python/commap_ros") &&
         std::system((std::string(kPython) + " -c 'import rosbag' >/dev/null 2>&1").c_str()) == 0;
}

#define REQUIRE_READY()                                                                                       \
  if (!ready())                                                                                               \
  GTEST_SKIP() << kPython << " with rosbag, ros/commap_ros/scripts/commap-bag or the generated messages "    \
                             "(make ros) is missing"

const char* kReadings =
    "x_src,y_src,x_dst,y_dst,rssi_dbm,robot,seq\n"
    "1,1,5,5,-60,0,0\n"
    "5,5,1,1,-61,1,0\n";

bool is_fifo(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

TEST(CommapBag, AnOutputThatIsAFifoIsWrittenInPlaceNotReplaced) {
  REQUIRE_READY();
  test::ScratchDir d("bag");
  test::spit(d("r.csv"), kReadings);
  ASSERT_EQ(::mkfifo(d("out").c_str(), 0600), 0);
  // A reader on the FIFO in the background, as `commap-bag export -o /dev/stdout | ...` has.
  auto r = sh("timeout 60 cat " + d("out") + " > " + d("got.bag") + " &", "export --readings " + d("r.csv") + " -o " + d("out"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(is_fifo(d("out"))) << "the FIFO was replaced by a regular file";
  EXPECT_EQ(test::slurp(d("got.bag")).rfind("#ROSBAG V2.0", 0), 0u) << "the reader got no bag";
  test::spit(d("m.bag"), "");
  ASSERT_EQ(sh("", "export --readings " + d("r.csv") + " -o " + d("m.bag")).status, 0);
  r = sh("timeout 60 cat " + d("out") + " > " + d("got.csv") + " &", "import " + d("m.bag") + " -o " + d("out"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(is_fifo(d("out")));
  EXPECT_EQ(test::slurp(d("got.csv")).rfind("x_src,y_src,x_dst,y_dst,rssi_dbm,robot,seq,t_s\n", 0), 0u) << test::slurp(d("got.csv"));
  // A new output gets the mode any new file gets, not mkstemp's 0600.
  struct stat st {};
  ASSERT_EQ(::stat(d("m.bag").c_str(), &st), 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
}

TEST(CommapBag, DirectoriesMissingFoldersAndEndlessInputsAreRefusedNamingThem) {
  REQUIRE_READY();
  test::ScratchDir d("bag");
  test::spit(d("r.csv"), kReadings);
  fs::create_directories(d("dir"));
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"export --readings " + d("r.csv") + " -o " + d("dir"), "-o " + d("dir") + ": is a directory"},
      {"export --readings " + d("r.csv") + " -o " + d("absent/x.bag"), "-o " + d("absent/x.bag") + ": its folder"},
      {"import /dev/zero -o " + d("x.csv"), "/dev/zero: not a regular file"},
      {"import " + d("dir") + " -o " + d("x.csv"), d("dir") + ": is a directory, not a rosbag"},
      {"export --readings /dev/zero -o " + d("x.bag"), "/dev/zero: larger than the limit"},
      {"export --readings " + d("r.csv") + " --trajectories " + d("dir") + " -o " + d("x.bag"),
       d("dir") + ": is a directory, not a CSV file"},
  };
  for (const auto& c : cases) {
    const auto r = sh("", c.args);
    EXPECT_EQ(r.status, 1) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find("commap-bag: " + c.expect), std::string::npos) << c.args << ": " << r.out;
    EXPECT_EQ(r.out.find(".tmp"), std::string::npos) << "names a temporary file: " << r.out;
    EXPECT_EQ(r.out.find("Traceback"), std::string::npos) << c.args << ": " << r.out;
  }
  EXPECT_FALSE(fs::exists(d("x.bag")));
  EXPECT_FALSE(fs::exists(d("x.csv")));
  EXPECT_TRUE(fs::is_directory(d("dir")));
}

}  // namespace
