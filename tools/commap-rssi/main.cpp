// commap-rssi: each WiFi peer's signal as nl80211 reports it, one JSON object per line, live
// from an interface or replayed from a capture of the kernel's raw replies.
#include <CLI/CLI.hpp>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/nl80211_socket.hpp"
#include "hal/nl80211/capture_file.hpp"
#include "hal/nl80211/peer_table.hpp"
#include "hal/nl80211/replay.hpp"
#include "tools/lib/station_json.hpp"

namespace {

using commap::hal::PeerTable;
namespace nl = commap::hal::nl;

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

int replay(const std::string& path, const PeerTable& peers) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "commap-rssi: cannot open %s: %s\n", path.c_str(), std::strerror(errno));
    return 2;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  PrintSink sink(peers);
  const nl::ReplayResult r = nl::replay_capture(bytes, sink);
  std::fflush(stdout);
  if (!r.ok) {
    std::fprintf(stderr, "commap-rssi: %s: %s\n", path.c_str(), r.error.c_str());
    return 2;
  }
  std::fprintf(stderr,
               "commap-rssi: replayed %llu chunks, %llu replies, %llu stations, %llu kernel "
               "errors, %llu unknown attributes\n",
               static_cast<unsigned long long>(r.chunks), static_cast<unsigned long long>(r.replies),
               static_cast<unsigned long long>(r.counters.stations),
               static_cast<unsigned long long>(r.kernel_errors),
               static_cast<unsigned long long>(r.counters.unknown_attributes));
  return 0;
}

int live(const std::string& iface, const PeerTable& peers, int period_ms, long count,
         const std::string& capture_path) {
  std::FILE* cap = nullptr;
  std::unique_ptr<nl::CaptureWriter> writer;
  if (!capture_path.empty()) {
    cap = std::fopen(capture_path.c_str(), "wb");
    if (!cap) {
      std::fprintf(stderr, "commap-rssi: cannot write %s: %s\n", capture_path.c_str(),
                   std::strerror(errno));
      return 2;
    }
    writer = std::make_unique<nl::CaptureWriter>(cap);
  }
  commap::hal::MonotonicClock clock;
  std::string error;
  auto r = commap::hal::open_nl80211_reader(iface, clock, peers, error, writer.get());
  if (!r) {
    std::fprintf(stderr, "commap-rssi: %s\n", error.c_str());
    if (cap) std::fclose(cap);
    return 1;
  }
  std::array<nl::StationInfo, commap::hal::kMaxPeers> stations{};
  const commap::hal::Nanos period = static_cast<commap::hal::Nanos>(period_ms) *
                                    commap::hal::kNanosPerMilli;
  commap::hal::Nanos next = clock.now();
  for (long k = 0; count == 0 || k < count; ++k) {
    const auto n = r->reader->poll_stations(stations);
    if (n) {
      for (std::size_t i = 0; i < *n; ++i) print_station(stations[i], peers);
    } else {
      std::fprintf(stderr, "commap-rssi: poll failed: %s (%s)\n",
                   nl::describe(r->reader->last_error()), std::strerror(r->reader->last_errno()));
    }
    std::fflush(stdout);
    if (writer && !writer->ok()) {
      std::fprintf(stderr, "commap-rssi: writing %s failed\n", capture_path.c_str());
      std::fclose(cap);
      return 2;
    }
    next += period;
    if (count == 0 || k + 1 < count) clock.sleep_until(next);
  }
  if (cap) std::fclose(cap);
  return 0;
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
  app.add_option("--replay", replay_path, "parse a capture file instead of polling");
  app.add_option("--capture", capture_path, "also save the raw kernel replies to this file");
  app.add_option("--period-ms", period_ms, "poll period in milliseconds")->check(CLI::Range(1, 3600000));
  app.add_option("--count", count, "number of polls (0: until interrupted)")->check(CLI::NonNegativeNumber);
  app.add_option("--peer", peer_args, "MAC=ROBOT_ID, adds \"robot_id\" to that peer's lines");
  CLI11_PARSE(app, argc, argv);

  PeerTable peers;
  for (const std::string& p : peer_args) {
    const auto eq = p.find('=');
    const auto mac = eq == std::string::npos ? std::nullopt
                                             : commap::hal::parse_mac(std::string_view(p).substr(0, eq));
    int id = -1;
    bool id_ok = false;
    if (mac && eq + 1 < p.size()) {
      try {
        std::size_t used = 0;
        id = std::stoi(p.substr(eq + 1), &used);
        id_ok = used == p.size() - eq - 1 && id >= 0;
      } catch (const std::exception&) {
      }
    }
    if (!mac || !id_ok || !peers.add(*mac, id)) {
      std::fprintf(stderr, "commap-rssi: bad --peer '%s' (want aa:bb:cc:dd:ee:ff=ID, ID >= 0, each MAC once)\n",
                   p.c_str());
      return 2;
    }
  }
  if (!replay_path.empty()) {
    if (!iface.empty() || !capture_path.empty()) {
      std::fprintf(stderr, "commap-rssi: --replay takes no IFACE and no --capture\n");
      return 2;
    }
    return replay(replay_path, peers);
  }
  if (iface.empty()) {
    std::fprintf(stderr, "commap-rssi: give an interface (IFACE) or --replay FILE\n%s",
                 app.help().c_str());
    return 2;
  }
  return live(iface, peers, period_ms, count, capture_path);
}
