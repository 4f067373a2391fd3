// The commap-rssi program (tools/commap-rssi): a missing or wired interface fails with a clear
// message; replay prints the committed captures' stations and refuses garbage with the offset;
// bad input and bad usage get their exit codes (1, 2); a failed capture never harms an
// existing file.
#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>


namespace commap::hal {
namespace {

bool is_clear_refusal_of_lo(const std::string& e) {
  return e.find("nl80211 not available") != std::string::npos ||
         e.find("lo is not a wireless interface") != std::string::npos;
}

// The commap-rssi binary next to this test binary's folder ($(BUILD)/tests/.. = $(BUILD)).
std::string tool_path() {
  std::array<char, PATH_MAX> exe{};
  const ssize_t n = ::readlink("/proc/self/exe", exe.data(), exe.size() - 1);
  std::string p(exe.data(), n > 0 ? static_cast<std::size_t>(n) : 0);
  p = p.substr(0, p.rfind('/'));  // .../tests
  p = p.substr(0, p.rfind('/'));  // $(BUILD)
  return p + "/commap-rssi";
}

struct ToolRun {
  int status = -1;
  std::string out;
  std::string err;
};

ToolRun run_tool(const std::string& args) {
  ToolRun r;
  const std::string tool = tool_path();
  EXPECT_EQ(::access(tool.c_str(), X_OK), 0) << tool << " is missing: `make test` builds it first";
  // stderr goes to a scratch file in the build folder, next to the test binary.
  const std::string err_path = tool.substr(0, tool.rfind('/')) + "/tests/commap-rssi-stderr-" +
                               std::to_string(::getpid()) + ".txt";
  const std::string cmd = tool + " " + args + " 2>" + err_path;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t k; (k = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, k);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_path);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  ::unlink(err_path.c_str());
  return r;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(CommapRssiTool, MissingInterfaceExitsWithAClearMessage) {
  const ToolRun r = run_tool("commapnone0 --count 1");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "commap-rssi: no such interface: commapnone0\n");
}

TEST(CommapRssiTool, WiredInterfaceExitsWithAClearMessage) {
  const ToolRun r = run_tool("lo --count 1 --period-ms 10");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(is_clear_refusal_of_lo(r.err)) << r.err;
}

TEST(CommapRssiTool, ReplayPrintsTheRecordedStations) {
  ToolRun r = run_tool("--replay tests/hal/data/nl80211_session.nlcap");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, read_text("tests/hal/data/nl80211_session.jsonl"));
  r = run_tool("--replay tests/hal/data/nl80211_one_station.nlcap");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, read_text("tests/hal/data/nl80211_one_station.jsonl"));
  EXPECT_NE(r.err.find("recorded kernel error reply"), std::string::npos) << r.err;
}

TEST(CommapRssiTool, ReplayAddsRobotIdsFromPeers) {
  const ToolRun r = run_tool("--replay tests/hal/data/nl80211_one_station.nlcap --peer 02:00:00:00:00:01=4");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out,
            "{\"mac\":\"02:00:00:00:00:01\",\"robot_id\":4,\"signal_dbm\":-48,\"signal_avg_dbm\":-50,"
            "\"inactive_ms\":40}\n");
  EXPECT_EQ(run_tool("--replay x --peer 02:00:00:00:00=4").status, 2);
}

TEST(CommapRssiTool, GarbageReplayIsAnErrorWithTheOffset) {
  ToolRun r = run_tool("--replay tests/hal/data/nl80211_garbage.nlcap");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "commap-rssi: tests/hal/data/nl80211_garbage.nlcap: offset 124: attribute length out "
            "of bounds (length 65520, 152 bytes remain)\n");
  r = run_tool("--replay tests/hal/data/nl80211_session.jsonl");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("offset 0: not a commap-rssi capture"), std::string::npos) << r.err;
  r = run_tool("--replay tests/hal/data/no-such-file.nlcap");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

// Replay inputs that are not captures end with exit status 1 and a message naming the file,
// at once: a directory (was an uncaught exception), /dev/zero (was unbounded), a 1 GB sparse
// file (was read whole before the 8-byte magic was checked), a huge file with the magic.
TEST(CommapRssiTool, ReplayRefusesNonCapturesAtOnce) {
  const std::string dir = ::testing::TempDir() + "commap-rssi-dir-" + std::to_string(::getpid());
  ASSERT_EQ(::mkdir(dir.c_str(), 0755), 0);
  ToolRun r = run_tool("--replay " + dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "commap-rssi: " + dir + ": is a directory, not a file\n");
  ::rmdir(dir.c_str());

  r = run_tool("--replay /dev/zero");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "commap-rssi: /dev/zero: offset 0: not a commap-rssi capture (the file must start with \"CMNLCAP1\")\n");

  const std::string sparse = ::testing::TempDir() + "commap-rssi-sparse-" + std::to_string(::getpid()) + ".nlcap";
  for (const bool with_magic : {false, true}) {
    {
      std::ofstream f(sparse, std::ios::binary | std::ios::trunc);
      if (with_magic) f << "CMNLCAP1";
    }
    ASSERT_EQ(::truncate(sparse.c_str(), off_t{1} << 30), 0);
    const auto t0 = std::chrono::steady_clock::now();
    r = run_tool("--replay " + sparse);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 1) << with_magic;
    EXPECT_EQ(r.out, "");
    EXPECT_LT(seconds, 3.0) << "a 1 GB file must be refused before it is read";
    if (with_magic)
      EXPECT_EQ(r.err, "commap-rssi: " + sparse + ": 1073741824 bytes, larger than the limit of 268435456 bytes\n");
    else
      EXPECT_NE(r.err.find(sparse + ": offset 0: not a commap-rssi capture"), std::string::npos) << r.err;
  }
  ::unlink(sparse.c_str());
}

// A record of 100 zero bytes: nlmsg_len 0 is named with the 100 bytes that remain (was 16,
// the header size).
TEST(CommapRssiTool, ZeroLengthMessageReportsTheBytesThatRemain) {
  const std::string path = ::testing::TempDir() + "commap-rssi-zeros-" + std::to_string(::getpid()) + ".nlcap";
  {
    std::ofstream f(path, std::ios::binary);
    f << "CMNLCAP1";
    f.put(100).put(0).put(0).put(0);
    for (int i = 0; i < 100; ++i) f.put(0);
  }
  const ToolRun r = run_tool("--replay " + path);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "commap-rssi: " + path +
                       ": offset 12: netlink message length under the 16-byte header (length 0, 100 bytes remain)\n");
  ::unlink(path.c_str());
}

// Robot ids are u16 on the radio: 65535 is the largest --peer id; 70000 (was accepted), a
// sign, hex or an empty id are usage errors (exit 2). So is an unknown option.
TEST(CommapRssiTool, PeerIdsAreValidated) {
  const std::string one = "--replay tests/hal/data/nl80211_one_station.nlcap --peer 02:00:00:00:00:01=";
  ToolRun r = run_tool(one + "65535");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"robot_id\":65535,"), std::string::npos) << r.out;
  for (const char* bad : {"70000", "-1", "+4", "0x10", "", "4x", "99999999999999999999999"}) {
    r = run_tool(one + bad);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_EQ(r.out, "") << bad;
    EXPECT_NE(r.err.find("bad --peer '02:00:00:00:00:01=" + std::string(bad) + "'"), std::string::npos) << r.err;
  }
  EXPECT_EQ(run_tool("--replay tests/hal/data/nl80211_one_station.nlcap --no-such-option").status, 2);
  EXPECT_EQ(run_tool("").status, 2);  // neither IFACE nor --replay
}

// Found by the careless-user review (round 5): --count took CLI11's NonNegativeNumber, so 0x10
// was 16 polls, -1 was refused with a 309-digit upper bound and 1.5 with "Could not convert";
// and --count or --period-ms with --replay were silently ignored (every record printed).
TEST(CommapRssiTool, CountIsAWholeDecimalAndPollingFlagsNeedAnInterface) {
  for (const char* bad : {"-1", "1.5", "1e3", "0x10", "99999999999999999999"}) {
    const ToolRun r = run_tool(std::string("commapnone0 --count ") + bad);
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.err;
    EXPECT_EQ(r.err.rfind(std::string("commap-rssi: --count: must be a whole decimal number from 0 to 1000000000, got '") +
                              bad + "'",
                          0),
              0u)
        << r.err;
  }
  const std::string replay = "--replay tests/hal/data/nl80211_one_station.nlcap ";
  for (const char* flag : {"--count 3", "--period-ms 10"}) {
    const ToolRun r = run_tool(replay + flag);
    EXPECT_EQ(r.status, 2) << flag << "\n" << r.err;
    EXPECT_EQ(r.out, "") << flag;
    EXPECT_NE(r.err.find("only when polling an interface, not with --replay"), std::string::npos) << r.err;
  }
  EXPECT_EQ(run_tool(replay).status, 0);
}

// --capture onto an existing file with an interface that does not exist: exit 1, and the old
// capture is untouched (it was cut to the 8-byte magic) with no temporary file left beside it.
TEST(CommapRssiTool, FailedCaptureKeepsTheExistingFile) {
  const std::string dir = ::testing::TempDir() + "commap-rssi-cap-" + std::to_string(::getpid());
  ASSERT_EQ(::mkdir(dir.c_str(), 0755), 0);
  const std::string path = dir + "/existing.nlcap";
  const std::string before = read_text("tests/hal/data/nl80211_session.nlcap");
  ASSERT_FALSE(before.empty());
  std::ofstream(path, std::ios::binary) << before;
  const ToolRun r = run_tool("commapnone0 --count 1 --capture " + path);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "commap-rssi: no such interface: commapnone0\n");
  EXPECT_EQ(read_text(path), before);
  std::size_t entries = 0;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) entries += e->d_name[0] != '.';
    ::closedir(d);
  }
  EXPECT_EQ(entries, 1u) << "a temporary capture was left in " << dir;
  // A capture into a folder that does not exist fails before anything is polled.
  const ToolRun r2 = run_tool("lo --count 1 --capture " + dir + "/no/such/folder.nlcap");
  EXPECT_EQ(r2.status, 1);
  EXPECT_NE(r2.err.find("cannot create a file there"), std::string::npos) << r2.err;
  // Standard output carries the JSON lines: a capture there is bad usage.
  EXPECT_EQ(run_tool("lo --count 1 --capture -").status, 2);
  ::unlink(path.c_str());
  ::rmdir(dir.c_str());
}

// A FIFO nobody writes to: refused at once as an empty non-capture (the open used to block
// for ever). The test itself would hang without the fix, so it runs under timeout.
TEST(CommapRssiTool, AFifoWithoutAWriterDoesNotHang) {
  const std::string fifo = "/tmp/commap-rssi-fifo-" + std::to_string(::getpid());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string cmd = "timeout 20 " + tool_path() + " --replay " + fifo + " >/dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  ::unlink(fifo.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 1);  // 124 would be the timeout
}

}  // namespace
}  // namespace commap::hal
