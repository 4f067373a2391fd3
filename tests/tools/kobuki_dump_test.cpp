// kobuki-dump: the JSON formatting of every sub-payload, one run of the binary on a stream
// file written by the emulator (with garbage between frames), one on the emulator's pty, and
// its exit codes for bad arguments (2) and unreadable inputs or devices (1).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pty.hpp"
#include "tools/lib/feedback_json.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal::kobuki {
namespace {

using namespace commap::tools;

std::string json(std::uint8_t id, const Feedback& fb) {
  char buf[512];
  const std::size_t n = format_feedback_json(id, fb, 3, buf);
  return std::string(buf, n);
}

TEST(KobukiDump, FormatsEverySubPayload) {
  Feedback fb;
  fb.basic = {65535, 1, 2, 4, 1234, 65000, -5, 7, 1, 22, 165, 2};
  EXPECT_EQ(json(1, fb),
            "{\"id\":1,\"frame\":3,\"timestamp_ms\":65535,\"bumper\":1,\"wheel_drop\":2,\"cliff\":4,"
            "\"left_encoder\":1234,\"right_encoder\":65000,\"left_pwm\":-5,\"right_pwm\":7,\"buttons\":1,"
            "\"charger\":22,\"battery\":165,\"overcurrent\":2}");
  fb.dock_ir = {1, 2, 32};
  EXPECT_EQ(json(3, fb), "{\"id\":3,\"frame\":3,\"right\":1,\"central\":2,\"left\":32}");
  fb.inertial.heading = -17999;
  fb.inertial.heading_rate = 250;
  EXPECT_EQ(json(4, fb), "{\"id\":4,\"frame\":3,\"heading\":-17999,\"heading_rate\":250}");
  fb.cliff = {10, 4095, 30};
  EXPECT_EQ(json(5, fb), "{\"id\":5,\"frame\":3,\"right\":10,\"centre\":4095,\"left\":30}");
  fb.current = {12, 34};
  EXPECT_EQ(json(6, fb), "{\"id\":6,\"frame\":3,\"left\":12,\"right\":34}");
  fb.hardware.raw = version_raw(1, 0, 4);
  fb.hardware.major = 1;
  fb.hardware.patch = 4;
  EXPECT_EQ(json(10, fb), "{\"id\":10,\"frame\":3,\"version\":65540,\"major\":1,\"minor\":0,\"patch\":4,\"slen\":4}");
  fb.firmware.raw = version_raw(1, 2, 0);
  fb.firmware.major = 1;
  fb.firmware.minor = 2;
  EXPECT_EQ(json(11, fb), "{\"id\":11,\"frame\":3,\"version\":66048,\"major\":1,\"minor\":2,\"patch\":0,\"slen\":4}");
  fb.gyro.frame_id = 9;
  fb.gyro.count = 6;
  fb.gyro.samples = 2;
  fb.gyro.sample[0] = {1, -2, 3};
  fb.gyro.sample[1] = {-4, 5, -6};
  EXPECT_EQ(json(13, fb),
            "{\"id\":13,\"frame\":3,\"frame_id\":9,\"count\":6,\"samples\":[{\"x\":1,\"y\":-2,\"z\":3},"
            "{\"x\":-4,\"y\":5,\"z\":-6}]}");
  fb.gpi.digital = 15;
  fb.gpi.analog = {1, 2, 3, 4095};
  EXPECT_EQ(json(16, fb), "{\"id\":16,\"frame\":3,\"digital_in\":15,\"analog_in\":[1,2,3,4095]}");
  fb.udid = {1, 2, 4294967295u};
  EXPECT_EQ(json(19, fb), "{\"id\":19,\"frame\":3,\"udid0\":1,\"udid1\":2,\"udid2\":4294967295}");
  fb.controller = {0, 100000, 100, 2000};
  EXPECT_EQ(json(21, fb), "{\"id\":21,\"frame\":3,\"type\":0,\"p\":100000,\"i\":100,\"d\":2000}");
  EXPECT_EQ(json(2, fb), "");
  char tiny[20];
  EXPECT_EQ(format_feedback_json(1, fb, 3, tiny), 0u);  // too small: nothing, not a cut line
}

TEST(KobukiDump, FormattingDoesNotAllocate) {
  Feedback fb;
  char buf[512];
  FinderCounters f;
  DumpCounters d;
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  for (std::uint8_t id : {1, 3, 4, 5, 6, 10, 11, 13, 16, 19, 21}) EXPECT_GT(format_feedback_json(id, fb, 0, buf), 0u);
  EXPECT_GT(format_summary_json(f, d, buf), 0u);
  EXPECT_EQ(wire.violations(), 0u);
}

std::string dump_binary() {
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return {};
  std::string p(exe, static_cast<std::size_t>(n));
  p = p.substr(0, p.rfind('/'));          // $(BUILD)/tests
  return p.substr(0, p.rfind('/')) + "/kobuki-dump";  // $(BUILD)/kobuki-dump
}

TEST(KobukiDump, RunsOnAStreamFile) {
  const std::string bin = dump_binary();
  if (::access(bin.c_str(), X_OK) != 0) GTEST_SKIP() << bin << " is not built (make builds it before the tests)";
  fake::KobukiEmulatorConfig c;
  c.faults.garbage_per_frame = 0.2;
  fake::KobukiEmulator emu(c);
  emu.receive(encode(RequestExtra{kExtraFirmwareVersion}).span());
  emu.step(1000 * kNanosPerMilli);  // 50 frames
  std::vector<std::uint8_t> bytes(20000);
  bytes.resize(emu.take_output(bytes));
  const std::string path = ::testing::TempDir() + "kobuki-dump-" + std::to_string(::getpid()) + ".bin";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
  std::FILE* p = ::popen((bin + " " + path).c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::vector<std::string> lines;
  char line[2048];
  while (std::fgets(line, sizeof line, p) != nullptr) lines.emplace_back(line);
  EXPECT_EQ(::pclose(p), 0);
  std::remove(path.c_str());
  ASSERT_FALSE(lines.empty());
  int basic = 0, firmware = 0, gyro = 0;
  for (const std::string& l : lines) {
    basic += l.rfind("{\"id\":1,", 0) == 0;
    firmware += l.rfind("{\"id\":11,", 0) == 0;
    gyro += l.rfind("{\"id\":13,", 0) == 0;
  }
  EXPECT_EQ(basic, 50);
  EXPECT_EQ(gyro, 50);
  EXPECT_EQ(firmware, 1);
  EXPECT_NE(lines[0].find("\"timestamp_ms\":20,"), std::string::npos) << lines[0];
  const std::string& summary = lines.back();
  EXPECT_EQ(summary.rfind("{\"summary\":true,", 0), 0u) << summary;
  EXPECT_NE(summary.find("\"frames\":50,"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"bytes\":" + std::to_string(bytes.size()) + ","), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"skipped_bytes\":" + std::to_string(emu.counters().garbage_bytes) + ","),
            std::string::npos)
      << summary;
  EXPECT_EQ(lines.size(), 50u * 7u + 1u + 1u);
}

// --device reads a live base: here the emulator behind a real pty, pumped in real time by a
// thread while the binary runs for a second.
TEST(KobukiDump, ReadsALiveDevice) {
  const std::string bin = dump_binary();
  if (::access(bin.c_str(), X_OK) != 0) GTEST_SKIP() << bin << " is not built (make builds it before the tests)";
  const std::string link = ::testing::TempDir() + "kobuki-dump-live-" + std::to_string(::getpid());
  fake::KobukiEmulator emu;
  fake::KobukiEmulatorPty pty(emu, link.c_str());
  ASSERT_STREQ(pty.error(), "");
  std::atomic<bool> stop{false};
  std::thread pump([&] {
    while (!stop) {
      emu.step(10 * kNanosPerMilli);
      pty.pump();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  std::FILE* p = ::popen((bin + " --device " + link + " --seconds 1 --request-versions 2>/dev/null").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::vector<std::string> lines;
  char line[2048];
  while (std::fgets(line, sizeof line, p) != nullptr) lines.emplace_back(line);
  const int rc = ::pclose(p);
  stop = true;
  pump.join();
  EXPECT_EQ(rc, 0);
  ASSERT_FALSE(lines.empty());
  int basic = 0, firmware = 0;
  for (const std::string& l : lines) {
    basic += l.rfind("{\"id\":1,", 0) == 0;
    firmware += l.rfind("{\"id\":11,", 0) == 0;
  }
  EXPECT_GT(basic, 10);       // about 50 in a second, fewer on a loaded machine
  EXPECT_EQ(firmware, 1);     // --request-versions was answered
  EXPECT_EQ(emu.counters().request_extras, 1u);
  EXPECT_EQ(lines.back().rfind("{\"summary\":true,", 0), 0u) << lines.back();
}

struct DumpRun {
  int status = -1;
  std::string out;  // stdout and stderr together
};

// Runs kobuki-dump under timeout(1), so a regression that hangs fails instead of stalling.
DumpRun run_dump(const std::string& args) {
  DumpRun r;
  std::FILE* p = ::popen(("timeout 20 " + dump_binary() + " " + args + " 2>&1 </dev/null").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  for (std::size_t k; (k = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, k);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// --seconds must be a finite number of seconds in 0..1e9: NaN ran forever, 9.3e9 overflowed
// the nanosecond deadline and ended at once with status 0. Both are usage errors now.
TEST(KobukiDump, RefusesSecondsThatAreNotAFiniteDuration) {
  if (::access(dump_binary().c_str(), X_OK) != 0) GTEST_SKIP() << "kobuki-dump is not built";
  for (const char* bad : {"nan", "inf", "-inf", "-1", "9.3e9", "1e400", "0x10", "", "1s"}) {
    const DumpRun r = run_dump(std::string("--device /dev/nonexistent --seconds '") + bad + "'");
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("--seconds"), std::string::npos) << bad << ": " << r.out;
  }
  EXPECT_EQ(run_dump("--no-such-option").status, 2);
}

// A device that cannot be opened at start is exit 1 with the reason, not a silent wait.
TEST(KobukiDump, MissingDeviceIsAnError) {
  if (::access(dump_binary().c_str(), X_OK) != 0) GTEST_SKIP() << "kobuki-dump is not built";
  DumpRun r = run_dump("--device /dev/nonexistent --seconds 5");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("kobuki-dump: /dev/nonexistent"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("No such file or directory"), std::string::npos) << r.out;
  r = run_dump("--device /dev/nonexistent");  // without --seconds it used to retry forever
  EXPECT_EQ(r.status, 1) << r.out;
  r = run_dump("--device /dev/null --seconds 1");  // exists, but is not a serial port
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("not a serial port"), std::string::npos) << r.out;
}

// An input file that cannot be read is exit 1 (bad input) naming it.
TEST(KobukiDump, UnreadableInputIsAnError) {
  if (::access(dump_binary().c_str(), X_OK) != 0) GTEST_SKIP() << "kobuki-dump is not built";
  DumpRun r = run_dump("/nonexistent/stream.bin");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("kobuki-dump: /nonexistent/stream.bin: cannot open"), std::string::npos) << r.out;
  const std::string dir = ::testing::TempDir() + "kobuki-dump-dir-" + std::to_string(::getpid());
  ASSERT_EQ(::mkdir(dir.c_str(), 0755), 0);
  r = run_dump(dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find(dir + ": read error: Is a directory"), std::string::npos) << r.out;
  ::rmdir(dir.c_str());
}

// A FIFO nobody writes to reads as an empty stream (the open used to block for ever).
TEST(KobukiDump, AFifoWithoutAWriterDoesNotHang) {
  const std::string fifo = "/tmp/kobuki-dump-fifo-" + std::to_string(::getpid());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const DumpRun r = run_dump(fifo);
  ::unlink(fifo.c_str());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("\"bytes\":0"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace commap::hal::kobuki

namespace commap::hal::kobuki {
namespace {

// Issue 21, case 19: `kobuki-dump /dev/zero` read for ever and never printed its summary. A
// device as the input is refused at once, naming it and --device; so is one on stdin.
TEST(KobukiDump, ADeviceAsTheInputFileIsRefusedNamingDevice) {
  if (::access(dump_binary().c_str(), X_OK) != 0) GTEST_SKIP() << "kobuki-dump is not built";
  const auto start = std::chrono::steady_clock::now();
  DumpRun r = run_dump("/dev/zero");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("kobuki-dump: /dev/zero: is a device"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--device /dev/zero"), std::string::npos) << r.out;
  std::FILE* p = ::popen(("timeout 20 " + dump_binary() + " - 2>&1 </dev/zero").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  for (std::size_t k; (k = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, k);
  const int st = ::pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1) << out;
  EXPECT_NE(out.find("kobuki-dump: standard input: is a device"), std::string::npos) << out;
  // /dev/null ends at once: still an empty stream.
  r = run_dump("/dev/null");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("\"bytes\":0"), std::string::npos) << r.out;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
}

// Found by the careless-user review (round 4): a FILE with --device was ignored (the device
// read instead), --seconds and --request-versions without --device were ignored (the file
// decoded, nothing stopped or sent), and a directory printed an empty stream's summary on
// stdout before its read error.
TEST(KobukiDump, OptionsThatNeedADeviceAndADirectoryAreRefused) {
  if (::access(dump_binary().c_str(), X_OK) != 0) GTEST_SKIP() << "kobuki-dump is not built";
  DumpRun r = run_dump("/dev/null --device /dev/nonexistent");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("kobuki-dump: input excludes --device"), std::string::npos) << r.out;
  r = run_dump("/dev/null --seconds 5");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("kobuki-dump: --seconds requires --device"), std::string::npos) << r.out;
  r = run_dump("/dev/null --request-versions");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("kobuki-dump: --request-versions requires --device"), std::string::npos) << r.out;
  const std::string dir = ::testing::TempDir() + "kobuki-dump-dir2-" + std::to_string(::getpid());
  ASSERT_EQ(::mkdir(dir.c_str(), 0755), 0);
  r = run_dump(dir);
  ::rmdir(dir.c_str());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("kobuki-dump: " + dir + ": read error: Is a directory"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("summary"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace commap::hal::kobuki
