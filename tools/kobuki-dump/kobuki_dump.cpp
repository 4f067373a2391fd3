// kobuki-dump: decodes a Kobuki byte stream (a file, stdin, or a live base through the termios
// driver) and prints one JSON object per line per decoded sub-payload, then a summary line.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>

#include "common/file_io.hpp"
#include "hal/kobuki/commands.hpp"
#include "hal/kobuki/feedback.hpp"
#include "tools/lib/feedback_json.hpp"
#include "hal/kobuki/frame_finder.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/termios_serial.hpp"
#include "tools/lib/cli.hpp"

namespace {

using namespace commap::hal;
using namespace commap::hal::kobuki;
using namespace commap::tools;

// --seconds is converted to nanoseconds on the monotonic clock (int64): a billion seconds
// (about 31 years) keeps that far from overflow and is longer than any run.
constexpr double kMaxSeconds = 1e9;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// Without SA_RESTART: a read blocked on a stream that never ends returns at Ctrl-C, so the dump
// still ends with its summary.
void catch_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

struct Dumper {
  FrameFinder finder;
  Feedback fb;
  DumpCounters counts;
  char line[1024];

  void on_payload(std::span<const std::uint8_t> payload) {
    const std::uint64_t frame = finder.counters().frames_ok;
    SubPayloadReader r(payload);
    SubPayload s;
    while (r.next(s)) {
      fb.present = 0;
      switch (decode_feedback(s, fb)) {
        case DecodeStatus::kOk: {
          ++counts.subpayloads;
          const std::size_t n = format_feedback_json(s.id, fb, frame, line);
          if (n > 0) std::printf("%.*s\n", static_cast<int>(n), line);
          break;
        }
        case DecodeStatus::kMalformed: ++counts.malformed_subpayloads; break;
        case DecodeStatus::kUnknown: ++counts.unknown_subpayloads; break;
      }
    }
  }
  void push(std::span<const std::uint8_t> bytes) {
    finder.push(bytes, [&](std::span<const std::uint8_t> p) { on_payload(p); });
  }
  // An error when standard output failed (a full disk, a closed pipe): the dump is incomplete.
  commap::Status finish() {
    finder.finish([&](std::span<const std::uint8_t> p) { on_payload(p); });
    const std::size_t n = format_summary_json(finder.counters(), counts, line);
    std::printf("%.*s\n", static_cast<int>(n), line);
    return commap::flush_stdout();
  }
};

// Says why standard output failed ("standard output: write failed (No space left on device)").
bool report_output(const commap::Status& st) {
  if (!st) std::fprintf(stderr, "kobuki-dump: %s\n", st.error().message.c_str());
  return static_cast<bool>(st);
}

int dump_file(const std::string& path) {
  // O_NONBLOCK so that a FIFO without a writer cannot block the open (it then reads as empty);
  // cleared at once, so a stream with a writer is read as it comes.
  std::FILE* f = stdin;
  if (path != "-") {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
    if (fd >= 0) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    f = fd >= 0 ? ::fdopen(fd, "rb") : nullptr;
    if (f == nullptr && fd >= 0) ::close(fd);
  }
  if (f == nullptr) {
    std::fprintf(stderr, "kobuki-dump: %s: cannot open: %s\n", path.c_str(), std::strerror(errno));
    return kExitBadInput;
  }
  // A device (/dev/zero, /dev/ttyUSB0) never ends: the dump ran until killed, without its
  // summary. A live base is --device's job; a capture is a file.
  // /dev/null is the one device that ends at once: an empty stream, as before.
  struct stat st {}, null_st {};
  const bool is_null = ::stat("/dev/null", &null_st) == 0;
  if (::fstat(::fileno(f), &st) == 0 && (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) &&
      !(is_null && st.st_rdev == null_st.st_rdev)) {
    std::fprintf(stderr,
                 "kobuki-dump: %s: is a device, not a stream file (a device never ends); read a live base with "
                 "--device %s\n",
                 path == "-" ? "standard input" : path.c_str(), path == "-" ? "DEVICE" : path.c_str());
    if (f != stdin) std::fclose(f);
    return kExitBadInput;
  }
  // A directory opens but cannot be read (EISDIR): refused before a summary of an empty stream
  // is printed on stdout as if it had been one.
  if (S_ISDIR(st.st_mode)) {
    std::fprintf(stderr, "kobuki-dump: %s: read error: Is a directory (give a stream file, - or --device)\n", path.c_str());
    if (f != stdin) std::fclose(f);
    return kExitBadInput;
  }
  catch_stop_signals();
  Dumper d;
  std::uint8_t buf[4096];
  std::size_t n;
  while (g_stop == 0 && (n = std::fread(buf, 1, sizeof buf, f)) > 0) d.push(std::span<const std::uint8_t>(buf, n));
  const bool failed = std::ferror(f) != 0 && g_stop == 0;
  const int read_errno = errno;
  if (f != stdin) std::fclose(f);
  const bool output_ok = report_output(d.finish());
  if (failed) {
    // A directory opens but cannot be read (EISDIR): say which.
    std::fprintf(stderr, "kobuki-dump: %s: read error: %s\n", path.c_str(), std::strerror(read_errno));
    return kExitBadInput;
  }
  return output_ok ? kExitOk : kExitBadInput;
}

int dump_device(const std::string& path, double seconds, bool request_versions) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  MonotonicClock clock;
  TermiosSerial serial(path.c_str());
  Dumper d;
  const Nanos start = clock.now();
  const Nanos end = seconds > 0 ? start + static_cast<Nanos>(seconds * 1e9) : 0;
  // A device that cannot be opened at start (a wrong path, not a tty) is an error, not a
  // wait: reconnecting is for a base that goes away during the run.
  serial.maintain(start);
  if (!serial.status().connected) {
    std::fprintf(stderr, "kobuki-dump: %s\n", serial.status().last_error);
    return kExitBadInput;
  }
  bool was_connected = false;
  bool reported_failure = false;  // one message per outage, not one per retry
  std::uint8_t buf[512];
  while (g_stop == 0 && (end == 0 || clock.now() < end)) {
    const Nanos now = clock.now();
    serial.maintain(now);
    const bool connected = serial.status().connected;
    if (connected != was_connected) {
      reported_failure = false;
      if (connected) {
        std::fprintf(stderr, "kobuki-dump: %s: connected\n", path.c_str());
        if (request_versions) {
          const FrameBuffer req = encode(RequestExtra{kExtraHardwareVersion | kExtraFirmwareVersion | kExtraUdid});
          (void)serial.write_all(req.span());
        }
      }
      was_connected = connected;
    }
    if (!connected && !reported_failure && serial.status().last_error[0] != '\0') {
      std::fprintf(stderr, "kobuki-dump: %s (retrying)\n", serial.status().last_error);
      reported_failure = true;
    }
    std::size_t n;
    while ((n = serial.read_some(buf)) > 0) d.push(std::span<const std::uint8_t>(buf, n));
    std::fflush(stdout);
    clock.sleep_until(now + 5 * kNanosPerMilli);
  }
  const bool output_ok = report_output(d.finish());
  std::fprintf(stderr, "kobuki-dump: %llu opens, %llu reconnects, %llu errors\n",
               static_cast<unsigned long long>(serial.status().opens),
               static_cast<unsigned long long>(serial.status().reconnects),
               static_cast<unsigned long long>(serial.status().errors));
  return output_ok ? kExitOk : kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kobuki-dump: decode a Kobuki byte stream into JSON lines (one per sub-payload, then a summary)"};
  std::string input = "-";
  std::string device;
  double seconds = 0;
  bool request_versions = false;
  auto* input_opt = app.add_option("input", input, "stream file to decode, or - for stdin")->capture_default_str()->check(commap::tools::file_name());
  auto* device_opt = app.add_option("--device", device, "read a live base instead (e.g. /dev/kobuki), until Ctrl-C or --seconds")->check(commap::tools::file_name());
  // A FILE with --device, or --seconds or --request-versions without it, was silently ignored
  // (kobuki-dump capture.bin --seconds 5 decoded the file and never stopped a device).
  input_opt->excludes(device_opt);
  app.add_option("--seconds", seconds, "with --device: stop after this many seconds (0: until Ctrl-C)")
      ->check(commap::tools::finite_decimal())
      ->check(commap::tools::decimal_in(0.0, kMaxSeconds))
      ->needs(device_opt);
  app.add_flag("--request-versions", request_versions,
               "with --device: send Request Extra (hardware, firmware, UDID) on each connect")
      ->needs(device_opt);
  if (const auto stop = commap::tools::parse_cli(app, argc, argv)) return *stop;
  if (!device.empty()) return dump_device(device, seconds, request_versions);
  return dump_file(input);
}
