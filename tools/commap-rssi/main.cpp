// commap-rssi: each WiFi peer's signal as nl80211 reports it, one JSON object per line, live
// from an interface or replayed from a capture of the kernel's raw replies.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "common/file_io.hpp"

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/nl80211_socket.hpp"
#include "hal/nl80211/capture_file.hpp"
#include "hal/nl80211/peer_table.hpp"
#include "hal/nl80211/replay.hpp"
#include "tools/lib/cli.hpp"
#include "tools/lib/station_json.hpp"

namespace {

using commap::hal::PeerTable;
using commap::tools::kExitBadInput;
using commap::tools::kExitOk;
using commap::tools::kExitUsage;
namespace nl = commap::hal::nl;

constexpr unsigned kMaxRobotId = 65535;
// --count: a billion polls is 31 years at the default period, and far below long's range.
constexpr long long kMaxPolls = 1000000000;

void print_station(const nl::StationInfo& s, const PeerTable& peers) {
  char line[256];
  if (commap::tools::format_station_json(s, &peers, line) > 0) std::printf("%s\n", line);
}

class PrintSink final : public nl::StationSink {
 public:
  explicit PrintSink(const PeerTable& peers) : peers_(peers) {}
  void on_station(const nl::StationInfo& s) override { print_station(s, peers_); }
  void on_kernel_error(std::size_t offset, int err) override {
    std::fprintf(stderr, "commap-rssi: offset %zu: recorded kernel error reply: %s (errno %d)\n",
                 offset, std::strerror(err), err);
  }

 private:
  const PeerTable& peers_;
};

// A replay reads the whole capture into memory; 256 MiB is days of 1 Hz polls of a full peer
// table, and anything larger (or endless, like /dev/zero) is refused before it is read.
constexpr std::size_t kMaxReplayBytes = std::size_t{256} << 20;

// Checks that `path` starts with the capture magic before the file is read whole, so a large
// file of anything else is refused after 8 bytes. Standard input ("-") cannot be peeked at;
// its magic is checked after the bounded read, by the replay itself.
commap::Status check_capture_magic(const std::string& path) {
  if (path == "-") return commap::Done{};
  // O_NONBLOCK so that a FIFO without a writer cannot block the open; cleared at once.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return commap::Error{path + ": cannot open: " + commap::errno_text(errno)};
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  struct stat st {};
  const bool is_dir = ::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode);
  char head[sizeof nl::kCaptureMagic] = {};
  std::size_t got = 0;
  int read_errno = 0;
  while (!is_dir && got < sizeof head) {
    const ssize_t k = ::read(fd, head + got, sizeof head - got);
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) read_errno = errno;
    if (k <= 0) break;
    got += static_cast<std::size_t>(k);
  }
  ::close(fd);
  if (is_dir) return commap::Error{path + ": is a directory, not a file"};
  if (read_errno != 0) return commap::Error{path + ": read failed: " + commap::errno_text(read_errno)};
  if (got < sizeof head || std::memcmp(head, nl::kCaptureMagic, sizeof head) != 0)
    return commap::Error{path + ": offset 0: not a commap-rssi capture (the file must start with \"CMNLCAP1\")"};
  return commap::Done{};
}

// Standard output failed (a full disk, a closed pipe): the lines are an output like any other.
bool stdout_failed() { return std::fflush(stdout) != 0 || std::ferror(stdout) != 0; }

int replay(const std::string& path, const PeerTable& peers) {
  if (commap::Status s = check_capture_magic(path); !s) {
    std::fprintf(stderr, "commap-rssi: %s\n", s.error().message.c_str());
    return kExitBadInput;
  }
  const auto bytes = commap::read_file(path, kMaxReplayBytes);
  if (!bytes) {
    std::fprintf(stderr, "commap-rssi: %s\n", bytes.error().message.c_str());
    return kExitBadInput;
  }
  PrintSink sink(peers);
  const nl::ReplayResult r = nl::replay_capture(bytes.value(), sink);
  if (stdout_failed()) {
    std::fprintf(stderr, "commap-rssi: standard output: write failed\n");
    return kExitBadInput;
  }
  if (!r.ok) {
    std::fprintf(stderr, "commap-rssi: %s: %s\n", path.c_str(), r.error.c_str());
    return kExitBadInput;
  }
  std::fprintf(stderr,
               "commap-rssi: replayed %llu chunks, %llu replies, %llu stations, %llu kernel "
               "errors, %llu unknown attributes\n",
               static_cast<unsigned long long>(r.chunks), static_cast<unsigned long long>(r.replies),
               static_cast<unsigned long long>(r.counters.stations),
               static_cast<unsigned long long>(r.kernel_errors),
               static_cast<unsigned long long>(r.counters.unknown_attributes));
  return kExitOk;
}

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// Sleeps until `deadline` in slices, so Ctrl-C ends even a long poll period promptly (the
// clock's own sleep resumes after a signal).
void sleep_until_or_stopped(commap::hal::MonotonicClock& clock, commap::hal::Nanos deadline) {
  constexpr commap::hal::Nanos kSlice = 50 * commap::hal::kNanosPerMilli;
  for (commap::hal::Nanos now = clock.now(); g_stop == 0 && now < deadline; now = clock.now())
    clock.sleep_until(std::min(deadline, now + kSlice));
}

// The capture is written to a temporary file next to FILE and renamed over it only at a clean
// end (--count reached, Ctrl-C, SIGTERM) with at least one record: a missing interface or a
// failed write never cuts an existing capture short.
int live(const std::string& iface, const PeerTable& peers, int period_ms, long count,
         const std::string& capture_path) {
  commap::AtomicFile cap;
  std::unique_ptr<nl::CaptureWriter> writer;
  if (!capture_path.empty()) {
    if (commap::Status s = cap.open(capture_path); !s) {
      std::fprintf(stderr, "commap-rssi: --capture %s\n", s.error().message.c_str());
      return kExitBadInput;
    }
    writer = std::make_unique<nl::CaptureWriter>(cap.stream());
  }
  commap::hal::MonotonicClock clock;
  auto opened = commap::hal::open_nl80211_reader(iface, clock, peers, writer.get());
  if (!opened.ok()) {
    std::fprintf(stderr, "commap-rssi: %s\n", opened.error().message.c_str());
    return kExitBadInput;
  }
  auto r = std::move(opened).value();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);  // a closed stdout becomes a write error, and the capture is kept
  std::array<nl::StationInfo, commap::hal::kMaxPeers> stations{};
  const commap::hal::Nanos period = static_cast<commap::hal::Nanos>(period_ms) *
                                    commap::hal::kNanosPerMilli;
  commap::hal::Nanos next = clock.now();
  bool output_failed = false;
  for (long k = 0; g_stop == 0 && (count == 0 || k < count); ++k) {
    const auto n = r->reader->poll_stations(stations);
    if (n) {
      for (std::size_t i = 0; i < *n; ++i) print_station(stations[i], peers);
    } else {
      std::fprintf(stderr, "commap-rssi: poll failed: %s (%s)\n",
                   nl::describe(r->reader->last_error()), std::strerror(r->reader->last_errno()));
    }
    if (stdout_failed()) {
      std::fprintf(stderr, "commap-rssi: standard output: write failed\n");
      output_failed = true;
      break;
    }
    if (writer && !writer->ok()) {
      std::fprintf(stderr, "commap-rssi: %s: write failed; the file was left as it was\n",
                   capture_path.c_str());
      return kExitBadInput;
    }
    next += period;
    if (count == 0 || k + 1 < count) sleep_until_or_stopped(clock, next);
  }
  if (writer && writer->records() > 0) {
    if (commap::Status s = cap.commit(); !s) {
      std::fprintf(stderr, "commap-rssi: %s\n", s.error().message.c_str());
      return kExitBadInput;
    }
  }
  return output_failed ? kExitBadInput : kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"commap-rssi: per-peer WiFi signal from nl80211, one JSON object per line"};
  std::string iface;
  std::string replay_path;
  std::string capture_path;
  int period_ms = 1000;
  long count = 0;
  std::vector<std::string> peer_args;
  app.add_option("IFACE", iface, "wireless interface to poll (e.g. wlan0)");
  app.add_option("--replay", replay_path, "parse a capture file instead of polling")->check(commap::tools::file_name());
  app.add_option("--capture", capture_path, "also save the raw kernel replies to this file")->check(commap::tools::file_name());
  app.add_option("--period-ms", period_ms, "poll period in milliseconds")->check(commap::tools::whole_in(1, 3600000));
  // A whole decimal as every tool's counts: CLI11's NonNegativeNumber took 0x10 and answered -1
  // with a 309-digit bound, and its conversion error said nothing of what a count is.
  app.add_option("--count", count, "number of polls (0: until interrupted)")
      ->check(commap::tools::whole_in(0, kMaxPolls));
  app.add_option("--peer", peer_args, "MAC=ROBOT_ID, adds \"robot_id\" to that peer's lines");
  if (const auto stop = commap::tools::parse_cli(app, argc, argv)) return *stop;

  PeerTable peers;
  for (const std::string& p : peer_args) {
    const auto eq = p.find('=');
    const auto mac = eq == std::string::npos ? std::nullopt
                                             : commap::hal::parse_mac(std::string_view(p).substr(0, eq));
    // Robot ids are u16 on the radio (hal/radio_frame.hpp), so 0..65535.
    const auto id = eq == std::string::npos ? std::nullopt : commap::tools::parse_u64(p.substr(eq + 1));
    const bool id_ok = id && *id <= kMaxRobotId;
    if (!mac || !id_ok || !peers.add(*mac, static_cast<int>(*id))) {
      std::fprintf(stderr,
                   "commap-rssi: bad --peer '%s': want aa:bb:cc:dd:ee:ff=ID with ID a decimal "
                   "robot id 0..%u, each MAC once, at most %zu peers\n",
                   p.c_str(), kMaxRobotId, commap::hal::kMaxPeers);
      return kExitUsage;
    }
  }
  if (!replay_path.empty()) {
    if (!iface.empty() || !capture_path.empty()) {
      std::fprintf(stderr, "commap-rssi: --replay takes no IFACE and no --capture\n");
      return kExitUsage;
    }
    // A replay reads the whole capture at once: a --count or --period-ms given with it was
    // silently ignored (the user asked for 3 polls and got every record).
    for (const char* polling : {"--count", "--period-ms"})
      if (app.count(polling) > 0) {
        std::fprintf(stderr, "commap-rssi: %s: only when polling an interface, not with --replay (it prints every record)\n",
                     polling);
        return kExitUsage;
      }
    return replay(replay_path, peers);
  }
  if (iface.empty()) {
    std::fprintf(stderr, "commap-rssi: give an interface (IFACE) or --replay FILE\n%s",
                 app.help().c_str());
    return kExitUsage;
  }
  if (capture_path == "-") {  // standard output carries the JSON lines
    std::fprintf(stderr, "commap-rssi: --capture needs a file name, not '-'\n");
    return kExitUsage;
  }
  return live(iface, peers, period_ms, count, capture_path);
}
