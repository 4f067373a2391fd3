// The live nl80211 path on a machine that may have no WiFi: opening a missing interface or a
// wired one fails with a clear message, and so does commap-rssi; its replay mode prints the
// committed captures' stations and refuses garbage with the offset.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <climits>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/nl80211_socket.hpp"

namespace commap::hal {
namespace {

bool is_clear_refusal_of_lo(const std::string& e) {
  return e.find("nl80211 not available") != std::string::npos ||
         e.find("lo is not a wireless interface") != std::string::npos;
}

TEST(Nl80211Live, MissingInterfaceFailsClearly) {
  MonotonicClock clock;
  PeerTable peers;
  std::string error;
  EXPECT_EQ(open_nl80211_reader("commapnone0", clock, peers, error), nullptr);
  EXPECT_EQ(error, "no such interface: commapnone0");
}

TEST(Nl80211Live, WiredInterfaceFailsClearly) {
  MonotonicClock clock;
  PeerTable peers;
  std::string error;
  // lo exists everywhere and is never wireless: either the kernel has no nl80211 at all, or
  // the station dump on lo is refused.
  EXPECT_EQ(open_nl80211_reader("lo", clock, peers, error), nullptr);
  EXPECT_TRUE(is_clear_refusal_of_lo(error)) << error;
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
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "commap-rssi: tests/hal/data/nl80211_garbage.nlcap: offset 124: attribute length out "
            "of bounds (length 65520, 152 bytes remain)\n");
  r = run_tool("--replay tests/hal/data/nl80211_session.jsonl");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("offset 0: not a commap-rssi capture"), std::string::npos) << r.err;
  r = run_tool("--replay tests/hal/data/no-such-file.nlcap");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace commap::hal
